#!/usr/bin/env python3
"""Keeps the shear histories of an ensemble's members small enough to commit.

    keep_member_histories.py ENSEMBLE DEST [--every STEPS]

For every member of ENSEMBLE/runs/<member> whose run.json says it completed, writes
DEST/runs/<member>/history.csv: the shear (and done) rows of its history.csv at every
STEPS-th step (default 2000) and its last row, with the columns that gather_ensemble.py and
plot_crushable_study.py read. DEST/runs then stands in for the ensemble's runs: gather and
plot from DEST on a machine that no longer has the runs. Only the standard library.
"""
import csv
import json
import os
import sys

COLUMNS = ["step", "time", "stage", "axial_strain", "volumetric_strain", "sigma_axial", "sigma_lateral",
           "deviator_stress", "area", "height", "grains", "splits", "psd_mass_slope", "fractal_dimension",
           "fractal_number_dimension"]


def completed(run):
    try:
        with open(os.path.join(run, "run.json")) as f:
            return json.load(f).get("status") == "completed"
    except (OSError, ValueError):
        return False


def keep(src, dest, every):
    with open(os.path.join(src, "history.csv"), newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("stage") in ("shear", "done")]
    if not rows:
        raise SystemExit(f"keep_member_histories: {src}/history.csv has no shear rows")
    missing = [c for c in COLUMNS if c not in rows[0]]
    if missing:
        raise SystemExit(f"keep_member_histories: {src}/history.csv lacks the columns {', '.join(missing)}")
    kept = [r for r in rows if int(r["step"]) % every == 0]
    if not kept or kept[-1] is not rows[-1]:
        kept.append(rows[-1])
    os.makedirs(dest, exist_ok=True)
    with open(os.path.join(dest, "history.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in kept:
            w.writerow([r[c] for c in COLUMNS])
    return len(kept)


def main(argv):
    args = argv[1:]
    every = 2000
    if "--every" in args:
        i = args.index("--every")
        every = int(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2 or every < 1:
        raise SystemExit(__doc__)
    ensemble, dest = args
    runs = os.path.join(ensemble, "runs")
    if not os.path.isdir(runs):
        raise SystemExit(f"keep_member_histories: no {runs}")
    for name in sorted(os.listdir(runs)):
        run = os.path.join(runs, name)
        if not completed(run):
            print(f"{name}: not completed, left out")
            continue
        print(f"{name}: {keep(run, os.path.join(dest, 'runs', name), every)} rows")


if __name__ == "__main__":
    main(sys.argv)
