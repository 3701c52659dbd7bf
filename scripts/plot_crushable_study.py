#!/usr/bin/python3
"""The crushable-polygon study's ensemble figures (docs/studies/crushable-biaxial.md).

usage: plot_crushable_study.py ENSEMBLE DEST

ENSEMBLE: a folder of scripts/crushable_ensemble.sh (runs/<member>/history.csv; `gather` run
first, for ensemble.csv). Writes to DEST:
  response.png   deviator stress [MPa] and volumetric strain (compression positive) against
                 axial strain of seed 1 of every strength and the unbreakable run (the study's
                 Fig. 5), splits against axial strain below
  peaks.png      peak deviator stress per strength: every member, the mean +- one standard
                 deviation, and the study's means and deviations (its Fig. 6)
  study.json     per strength: members, mean and sample standard deviation of the peak deviator
                 stress [Pa] and of the final mass slope b, beside the study's values
"""
import csv
import json
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The study's Fig. 6 and §4.2: strength [Pa] -> (mean peak q [MPa], sd [MPa], final D).
PAPER = {2.0e6: (2.49, 0.125, 2.645), 2.5e6: (3.07, 0.137, 2.697), 3.0e6: (3.28, 0.061, 2.715)}
PAPER_INITIAL_D = 2.903


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def label(strength):
    return "unbreakable" if math.isinf(strength) else f"tau_f0 = {strength / 1e6:.1f} MPa"


def save(fig, dest, name):
    fig.tight_layout()
    fig.savefig(os.path.join(dest, name), dpi=130)
    plt.close(fig)


def shear_rows(path):
    return [r for r in read_csv(path) if r["stage"] in ("shear", "done")]


def main(ens, dest):
    os.makedirs(dest, exist_ok=True)
    members = read_csv(os.path.join(ens, "ensemble.csv"))
    for m in members:
        m["strength"] = float(m["strength"])
        m["peak_deviator_stress"] = float(m["peak_deviator_stress"])
    strengths = sorted({m["strength"] for m in members})

    fig, (ax_q, ax_v, ax_s) = plt.subplots(3, 1, figsize=(6.5, 9), sharex=True)
    for s in strengths:
        first = sorted((m for m in members if m["strength"] == s), key=lambda m: int(m["seed"]))[0]
        rows = shear_rows(os.path.join(ens, "runs", first["member"], "history.csv"))
        e = [100 * float(r["axial_strain"]) for r in rows]
        ax_q.plot(e, [float(r["deviator_stress"]) / 1e6 for r in rows], label=label(s) + ("" if math.isinf(s) else f" (seed {first['seed']})"))
        ax_v.plot(e, [100 * float(r["volumetric_strain"]) for r in rows])
        ax_s.plot(e, [int(r["splits"]) for r in rows])
    for s, (q, sd, _) in PAPER.items():
        ax_q.axhline(q, ls=":", lw=0.8, color="grey")
        ax_q.text(0.3, q, f"study's mean peak, {s / 1e6:.1f} MPa", fontsize=7, va="bottom", color="grey")
    ax_q.set_ylabel("deviator stress q [MPa]")
    ax_v.set_ylabel("volumetric strain [%] (compression +)")
    ax_s.set_ylabel("splits")
    ax_s.set_xlabel("axial strain [%]")
    ax_q.legend(fontsize=8)
    save(fig, dest, "response.png")

    summary = {}
    fig, ax = plt.subplots(figsize=(5.5, 4))
    finite = [s for s in strengths if not math.isinf(s)]
    for s in strengths:
        peaks = [m["peak_deviator_stress"] / 1e6 for m in members if m["strength"] == s]
        x = s / 1e6 if not math.isinf(s) else (max(finite) / 1e6 + 0.5 if finite else 1.0)
        ax.plot([x] * len(peaks), peaks, "o", ms=3, color="tab:blue", alpha=0.5)
        mean = statistics.fmean(peaks)
        sd = statistics.stdev(peaks) if len(peaks) > 1 else math.nan
        ax.errorbar([x], [mean], yerr=[[0 if math.isnan(sd) else sd]], fmt="x", color="tab:blue", capsize=4, ms=8)
        slopes = [float(m["final_psd_mass_slope"]) for m in members if m["strength"] == s]
        slopes = [b for b in slopes if not math.isnan(b)]
        entry = {"members": len(peaks), "peak_deviator_stress_mean": mean * 1e6,
                 "peak_deviator_stress_sd": None if math.isnan(sd) else sd * 1e6,
                 "final_psd_mass_slope_mean": statistics.fmean(slopes) if slopes else None}
        if s in PAPER:
            q, psd, d = PAPER[s]
            entry.update({"study_peak_mean": q * 1e6, "study_peak_sd": psd * 1e6, "study_final_D": d})
        summary[label(s)] = entry
    for s, (q, sd, _) in PAPER.items():
        ax.errorbar([s / 1e6 + 0.05], [q], yerr=[[sd]], fmt="s", color="tab:red", capsize=4, ms=5,
                    label="study (mean ± sd)" if s == 2.0e6 else None)
    ax.plot([], [], "x", color="tab:blue", label="grainlab (members, mean ± sd)")
    ticks = [s / 1e6 for s in finite] + ([max(finite) / 1e6 + 0.5] if any(math.isinf(s) for s in strengths) and finite else [])
    ax.set_xticks(ticks, [f"{t:.1f}" for t in ticks[:len(finite)]] + (["unbreakable"] if len(ticks) > len(finite) else []))
    ax.set_xlabel("characteristic strength tau_f0 [MPa]")
    ax.set_ylabel("peak deviator stress [MPa]")
    ax.legend(fontsize=8)
    save(fig, dest, "peaks.png")
    summary["study_initial_D"] = PAPER_INITIAL_D
    with open(os.path.join(dest, "study.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
