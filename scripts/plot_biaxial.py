#!/usr/bin/python3
"""Figures of `grainlab analyze` for a 2D biaxial run, from the tables it wrote in DIR
(matplotlib, Debian's python3; the crushable-polygon study's figures).

usage: plot_biaxial.py DIR [last|all]

Over the run:
  response.png      deviator stress and volumetric strain against axial strain (the run's history.csv,
                    named in macroscopic.json),
                    with the broken grains per 0.5 % of axial strain (breakage_bins.csv)
  psd.png           mass passing against size at the first and the last shear frame
  fractal.png       the mass slope b (the study's D), 3 - b and D_n against axial strain
  bands.png         band inclinations against axial strain, with the Mohr-Coulomb and Roscoe angles
  mobilisation.png  mean friction mobilisation I_m inside and outside the band, and of all contacts
  speeds.png        mean translational and rotational speed of the fragments and of all grains
Per shear frame STEP (the last one, or all):
  maps_STEP.png     accumulated rotation, local porosity and fragments per d*50 square
  strong_STEP.png   the strong force chains (normal force above f_mean + 2 f_0)

Strains in %, lengths in mm, stresses in MPa. Each figure comes from a function that returns
it; main() saves them.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    """Rows of a CSV as dicts of floats (empty fields: NaN; text kept)."""
    if not os.path.exists(path):
        return []
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v) if v != "" else math.nan
                except ValueError:
                    row[k] = v
            rows.append(row)
    return rows


def col(rows, key):
    return np.array([r[key] for r in rows], dtype=float)


def fig_response(history, bins):
    shear = [r for r in history if r.get("stage") in ("shear", "done")]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    if shear:
        e = 100 * col(shear, "axial_strain")
        ax[0].plot(e, col(shear, "deviator_stress") / 1e6, "k-")
        ax[1].plot(e, 100 * col(shear, "volumetric_strain"), "k-")
    ax[0].set_xlabel("axial strain [%]")
    ax[0].set_ylabel("deviator stress [MPa]")
    ax[1].set_xlabel("axial strain [%]")
    ax[1].set_ylabel("volumetric strain [%] (compression +)")
    if bins and sum(r["splits"] for r in bins) > 0:
        twin = ax[0].twinx()
        lo = 100 * col(bins, "axial_strain_lo")
        twin.bar(lo + 0.25, col(bins, "splits"), width=0.45, color="darkcyan", alpha=0.5)
        twin.set_ylabel("broken grains per 0.5 %")
    fig.tight_layout()
    return fig


def fig_psd(psd):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    steps = sorted({r["step"] for r in psd})
    for s in [steps[0], steps[-1]] if steps else []:
        rows = [r for r in psd if r["step"] == s]
        ax.semilogx(1000 * col(rows, "sieve"), 100 * col(rows, "passing"), "o-", ms=3,
                    label=f"axial strain {100 * rows[0]['axial_strain']:.1f} %")
    ax.set_xlabel("area-equivalent diameter [mm]")
    ax.set_ylabel("mass passing [%]")
    ax.legend()
    fig.tight_layout()
    return fig


def fig_fractal(fr):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    if fr:
        e = 100 * col(fr, "axial_strain")
        ax.plot(e, col(fr, "psd_mass_slope"), "k-o", ms=3, label="mass slope b (the study's D)")
        ax.plot(e, col(fr, "fractal_dimension"), "b--", label="3 - b")
        ax.plot(e, col(fr, "fractal_number_dimension"), "r:", label="number-based D_n")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("fractal measure [-]")
    ax.legend()
    fig.tight_layout()
    return fig


def fig_bands(bands, macro):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    rows = [r for r in bands if isinstance(r.get("inclination_deg"), float) and not math.isnan(r["inclination_deg"])]
    if rows:
        ax.plot(100 * col(rows, "axial_strain"), col(rows, "inclination_deg"), "ko", ms=4, label="band(s) found")
    for key, style, name in (("mohr_coulomb_band_deg", "y-", "Mohr-Coulomb"), ("roscoe_band_deg", "b--", "Roscoe")):
        v = macro.get(key)
        if v is not None:
            ax.axhline(v, ls=style[1:], color=style[0], label=f"{name} {v:.1f} deg")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("inclination from the minor principal direction [deg]")
    ax.set_ylim(0, 90)
    ax.legend()
    fig.tight_layout()
    return fig


def fig_mobilisation(mob):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    if mob:
        e = 100 * col(mob, "axial_strain")
        ax.plot(e, col(mob, "im_band"), "r-o", ms=3, label="inside the band")
        ax.plot(e, col(mob, "im_outside"), "b-s", ms=3, label="outside")
        ax.plot(e, col(mob, "im_all"), "k:", label="all contacts")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("mean friction mobilisation I_M [-]")
    ax.legend()
    fig.tight_layout()
    return fig


def fig_speeds(sp):
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    if sp:
        e = 100 * col(sp, "axial_strain")
        ax[0].plot(e, 1000 * col(sp, "speed_all"), "k-o", ms=3, label="all grains")
        ax[0].plot(e, 1000 * col(sp, "speed_fragments"), "r-s", ms=3, label="fragments")
        ax[1].plot(e, col(sp, "spin_all"), "k-o", ms=3, label="all grains")
        ax[1].plot(e, col(sp, "spin_fragments"), "r-s", ms=3, label="fragments")
    ax[0].set_ylabel("mean translational speed [mm/s]")
    ax[1].set_ylabel("mean rotational speed [rad/s]")
    for a in ax:
        a.set_xlabel("axial strain [%]")
        a.legend()
    fig.tight_layout()
    return fig


def fig_maps(rows, title):
    nx = int(max(r["ix"] for r in rows)) + 1
    ny = int(max(r["iy"] for r in rows)) + 1
    x = 1000 * col(rows, "x")
    y = 1000 * col(rows, "y")
    h = (x.max() - x.min()) / max(nx - 1, 1) if nx > 1 else 1
    extent = [x.min() - h / 2, x.max() + h / 2, y.min() - h / 2, y.max() + h / 2]
    # (height from the specimen's shape: three panels of about 2.8 in wide, colour bars beside)
    aspect = (extent[3] - extent[2]) / max(extent[1] - extent[0], 1e-12)
    fig, ax = plt.subplots(1, 3, figsize=(12, min(12.0, 2.8 * aspect + 1.3)))
    for a, key, name, cmap in zip(ax, ("rotation_deg", "porosity", "fragments"),
                                  ("|rotation| [deg]", "local porosity [-]", "fragments per d*50 square"),
                                  ("jet", "viridis", "magma_r")):
        v = col(rows, key).reshape(ny, nx)
        finite = v[np.isfinite(v)]
        # (colour scale to the 99th percentile: a few spinning fragments would wash out the band)
        top = np.percentile(finite, 99) if finite.size else None
        im = a.imshow(np.ma.masked_invalid(v), origin="lower", extent=extent, cmap=cmap, interpolation="nearest",
                      vmax=top if top and top > 0 else None)
        fig.colorbar(im, ax=a, shrink=0.9, label=name)
        a.set_xlabel("x [mm]")
        a.set_aspect("equal")
    ax[0].set_ylabel("y [mm]")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig_strong(rows, title):
    from matplotlib.collections import LineCollection
    fig, ax = plt.subplots(figsize=(5, 8.5))
    if rows:
        seg = [((1000 * r["xa"], 1000 * r["ya"]), (1000 * r["xb"], 1000 * r["yb"])) for r in rows]
        f = col(rows, "normal_force")
        ax.add_collection(LineCollection(seg, linewidths=0.3 + 2.0 * f / f.max(), colors="k"))
        ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    d = argv[1]
    which = argv[2] if len(argv) > 2 else "last"
    macro = json.load(open(os.path.join(d, "macroscopic.json"))) if os.path.exists(os.path.join(d, "macroscopic.json")) else {}
    history = read(macro.get("history") or os.path.join(d, os.pardir, "history.csv"))
    figs = {
        "response.png": fig_response(history, read(os.path.join(d, "breakage_bins.csv"))),
        "psd.png": fig_psd(read(os.path.join(d, "psd.csv"))),
        "fractal.png": fig_fractal(read(os.path.join(d, "fractal.csv"))),
        "bands.png": fig_bands(read(os.path.join(d, "bands.csv")), macro),
        "mobilisation.png": fig_mobilisation(read(os.path.join(d, "mobilisation.csv"))),
        "speeds.png": fig_speeds(read(os.path.join(d, "speeds.csv"))),
    }
    for name, fig in figs.items():
        fig.savefig(os.path.join(d, name), dpi=120)
        plt.close(fig)
    # (the frames this analysis wrote, from its fractal.csv: not older maps left in DIR)
    strains = {int(r["step"]): r["axial_strain"] for r in read(os.path.join(d, "fractal.csv"))}
    steps = sorted(strains)
    for s in steps if which == "all" else steps[-1:]:
        title = f"axial strain {100 * strains.get(s, math.nan):.1f} % (step {s})"
        fig = fig_maps(read(os.path.join(d, f"maps_{s}.csv")), title)
        fig.savefig(os.path.join(d, f"maps_{s}.png"), dpi=110)
        plt.close(fig)
        strong = os.path.join(d, f"strong_{s}.csv")
        if os.path.exists(strong):
            fig = fig_strong(read(strong), "strong force chains, " + title)
            fig.savefig(os.path.join(d, f"strong_{s}.png"), dpi=130)
            plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
