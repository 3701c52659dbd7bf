#!/usr/bin/env python3
"""Gathers an ensemble of biaxial runs (scripts/crushable_ensemble.sh) into one table.

    gather_ensemble.py DIR

Reads DIR/runs/<member>/history.csv (and breakage.csv) of every member, named
tau<strength>_seed<seed> or unbreakable, and writes
  DIR/ensemble.csv          one row per member: strength [Pa] (inf: unbreakable), seed, peak
                            deviator stress [Pa] and the axial strain at it, and at the end of
                            the run: axial strain, deviator stress [Pa], volumetric strain,
                            grains, splits; the size distribution's mass slope b (the study's
                            D) at the start of shearing and at the end, and D_n at the end;
                            complete (1 if the run reached its target strain)
  DIR/ensemble_summary.csv  per strength: members, and the mean and sample standard deviation
                            of the peak deviator stress, its strain, the splits and the final b.
Only the standard library: runs on any Python 3.
"""
import csv
import math
import os
import re
import sys


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def member(dir_path, name):
    m = re.fullmatch(r"tau([0-9.eE+-]+)_seed(\d+)", name)
    if m:
        strength, seed = float(m.group(1)), int(m.group(2))
    elif name == "unbreakable":
        strength, seed = math.inf, 0
    else:
        return None
    hist = os.path.join(dir_path, "history.csv")
    if not os.path.exists(hist):
        print(f"gather_ensemble: {name}: no history.csv (not run yet?); skipped", file=sys.stderr)
        return None
    rows = [r for r in read_rows(hist) if r.get("stage") in ("shear", "done")]
    if not rows:
        print(f"gather_ensemble: {name}: no shear rows yet; skipped", file=sys.stderr)
        return None
    q = [float(r["deviator_stress"]) for r in rows]
    k = max(range(len(q)), key=lambda i: q[i])
    last = rows[-1]
    return {
        "member": name,
        "strength": strength,
        "seed": seed,
        "peak_deviator_stress": q[k],
        "axial_strain_at_peak": float(rows[k]["axial_strain"]),
        "final_axial_strain": float(last["axial_strain"]),
        "final_deviator_stress": float(last["deviator_stress"]),
        "final_volumetric_strain": float(last["volumetric_strain"]),
        "grains": int(last["grains"]),
        "splits": int(last["splits"]),
        # the size distribution's mass slope b (the study's D) at the start of shearing and at the end
        "initial_psd_mass_slope": number(rows[0].get("psd_mass_slope")),
        "final_psd_mass_slope": number(last.get("psd_mass_slope")),
        "final_fractal_number_dimension": number(last.get("fractal_number_dimension")),
        "complete": int(last["stage"] == "done"),
    }


def number(text):
    """A history field as a number (NaN when empty or missing: runs before the column)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def mean_sd(values):
    n = len(values)
    if n == 0:
        return math.nan, math.nan
    m = sum(values) / n
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1)) if n > 1 else math.nan
    return m, sd


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    runs = os.path.join(root, "runs")
    if not os.path.isdir(runs):
        sys.exit(f"gather_ensemble: no {runs} (run crushable_ensemble.sh jobs and run first)")
    members = [m for m in (member(os.path.join(runs, n), n) for n in sorted(os.listdir(runs))) if m]
    if not members:
        sys.exit(f"gather_ensemble: no member of {runs} has shear results yet")
    members.sort(key=lambda m: (m["strength"], m["seed"]))
    out = os.path.join(root, "ensemble.csv")
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(members[0].keys()))
        w.writeheader()
        w.writerows(members)
    summary = os.path.join(root, "ensemble_summary.csv")
    with open(summary, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strength", "members", "complete", "peak_deviator_stress_mean", "peak_deviator_stress_sd",
                    "axial_strain_at_peak_mean", "axial_strain_at_peak_sd", "splits_mean", "splits_sd",
                    "final_psd_mass_slope_mean", "final_psd_mass_slope_sd"])
        for s in sorted({m["strength"] for m in members}):
            group = [m for m in members if m["strength"] == s]
            row = [s, len(group), sum(m["complete"] for m in group)]
            for key in ("peak_deviator_stress", "axial_strain_at_peak", "splits", "final_psd_mass_slope"):
                row += list(mean_sd([m[key] for m in group]))
            w.writerow(row)
    print(f"{len(members)} members -> {out}, {summary}")


if __name__ == "__main__":
    main()
