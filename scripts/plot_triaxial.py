#!/usr/bin/python3
"""Summary plot of a grainlab triaxial run: stress ratio sigma1/sigma3 and volumetric strain
against axial strain over the shear stage, from OUT/history.csv, written to OUT/triaxial.png.

    plot_triaxial.py OUT        (Debian's python3-matplotlib; grainlab calls it at the end of a run)
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    path = os.path.join(out, "history.csv")
    with open(path) as f:
        rows = [r for r in csv.DictReader(l for l in f if not l.startswith("#"))]
    shear = [r for r in rows if r.get("stage") in ("shear", "done") and r["axial_strain"] != ""]
    if not shear:
        sys.exit(f"{path}: no shear-stage rows to plot")
    ea = [100 * float(r["axial_strain"]) for r in shear]
    ratio = [float(r["stress_ratio"]) for r in shear]
    ev = [100 * float(r["volumetric_strain"]) for r in shear]
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    a.plot(ea, ratio, color="tab:blue", label=r"measured: $\sigma_{axial}/\sigma_{radial}$")
    # The LS-DEM study's definition: the axial stress over the applied cell pressure.
    if "stress_ratio_cell" in shear[0] and shear[0]["stress_ratio_cell"] != "":
        a.plot(ea, [float(r["stress_ratio_cell"]) for r in shear], color="tab:green", lw=1,
               label=r"$\sigma_{axial}$ / cell pressure")
        a.legend(fontsize=8, loc="lower right")
    a.set_ylabel(r"stress ratio $\sigma_1/\sigma_3$ [-]")
    a.grid(alpha=0.3)
    b.plot(ea, ev, color="tab:red")
    b.axhline(0, color="k", lw=0.5)
    b.set_ylabel("volumetric strain [%] (compression +)")
    b.set_xlabel("axial strain [%]")
    b.grid(alpha=0.3)
    peak = max(range(len(ratio)), key=lambda k: ratio[k])
    a.annotate(f"peak {ratio[peak]:.2f} at {ea[peak]:.1f} %", (ea[peak], ratio[peak]), textcoords="offset points",
               xytext=(10, -15))
    fig.suptitle(f"triaxial test: {os.path.basename(os.path.abspath(out))}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "triaxial.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
