#!/usr/bin/python3
"""Figures of `grainlab analyze` from the tables it wrote in DIR (matplotlib, Debian's python3).

usage: plot_analysis.py DIR [last|all]

Per increment FROM_TO (the last one, or all):
  section_FROM_TO.png    band-aligned vertical section: grains within one D50 of it, coloured by
                         eps_s, by rotation and by porosity, with the band's trace
  horizontal_FROM_TO.png horizontal sections at 1/4, 1/2 and 3/4 of the height, by eps_s
  profiles_FROM_TO.png   eps_s and rotation against distance from the band's centre surface
  rose_FROM_TO.png       contact-force density against direction, in and outside the band
  strong_FROM_TO.png     strong force chains (above the mean force) in the section
Over all increments:
  inclination.png        band inclination against axial strain, with the Mohr-Coulomb, Roscoe
                         and Arthur angles of the macroscopic response
  porosity.png           porosity in the measurement spheres against axial strain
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


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def col(rows, name):
    return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])


def band_rows(bands, tag):
    f, t = tag.split("_", 1)
    return [b for b in bands if b["from"] == f and b["to"] == t]


def section(d, tag, bands):
    g = read_csv(os.path.join(d, f"grains_{tag}.csv"))
    rows = band_rows(bands, tag)
    d50 = float(rows[0]["d50"])
    u, z, sd = col(g, "section_u"), col(g, "z"), col(g, "section_d")
    keep = np.abs(sd) < d50
    fields = [("eps_s", "incremental deviatoric strain $\\varepsilon_s$"), ("rotation_deg", "incremental rotation [deg]"),
              ("porosity", "Laguerre cell porosity")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 6), constrained_layout=True)
    for ax, (name, label) in zip(axes, fields):
        v = col(g, name)[keep]
        if np.all(np.isnan(v)):
            ax.set_axis_off()
            continue
        lo, hi = (np.nanpercentile(v, 1), np.nanpercentile(v, 99)) if name == "porosity" else (0, np.nanpercentile(v, 99))
        sc = ax.scatter(u[keep], z[keep], c=v, s=12, cmap="viridis", vmin=lo, vmax=hi)
        fig.colorbar(sc, ax=ax, label=label)
        b = rows[0]
        if b["kind"] in ("single", "x") and b["nz"] != "":
            nh, nz, cz = math.hypot(float(b["nx"]), float(b["ny"])), float(b["nz"]), float(b["cz"])
            if nz > 1e-9:
                uu = np.array([np.nanmin(u[keep]), np.nanmax(u[keep])])
                ax.plot(uu, cz - nh / nz * uu, "r--", lw=1, label="band plane")
                ax.legend(loc="upper right")
        ax.set_aspect("equal")
        ax.set_xlabel("distance along the dip direction [length]")
        ax.set_ylabel("z [length]")
    fig.suptitle(f"increment {tag}: band-aligned vertical section (|d| < D50), band: {rows[0]['kind']}")
    fig.savefig(os.path.join(d, f"section_{tag}.png"), dpi=110)
    plt.close(fig)


def horizontal(d, tag, bands):
    g = read_csv(os.path.join(d, f"grains_{tag}.csv"))
    d50 = float(band_rows(bands, tag)[0]["d50"])
    x, y, z, e = col(g, "x"), col(g, "y"), col(g, "z"), col(g, "eps_s")
    lo, hi = np.nanmin(z), np.nanmax(z)
    vmax = np.nanpercentile(e, 99)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5), constrained_layout=True)
    for ax, f in zip(axes, (0.25, 0.5, 0.75)):
        h = lo + f * (hi - lo)
        keep = np.abs(z - h) < d50 / 2
        sc = ax.scatter(x[keep], y[keep], c=e[keep], s=16, cmap="viridis", vmin=0, vmax=vmax)
        ax.set_aspect("equal")
        ax.set_title(f"z = {h:.4g} ({f:.2f} H)")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.colorbar(sc, ax=axes, label="$\\varepsilon_s$")
    fig.suptitle(f"increment {tag}: horizontal sections")
    fig.savefig(os.path.join(d, f"horizontal_{tag}.png"), dpi=110)
    plt.close(fig)


def profiles(d, tag):
    p = read_csv(os.path.join(d, f"profiles_{tag}.csv"))
    if not p:
        return
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for band in sorted(set(r["band"] for r in p)):
        rows = [r for r in p if r["band"] == band]
        x = col(rows, "distance_d50")
        axes[0].plot(x, col(rows, "eps_s"), "o-", ms=3, label=f"band {band}")
        axes[1].plot(x, col(rows, "rotation_deg"), "o-", ms=3, label=f"band {band}")
    axes[0].set_ylabel("mean $\\varepsilon_s$")
    axes[1].set_ylabel("mean rotation [deg]")
    for ax in axes:
        ax.set_xlabel("distance from the band's centre surface [D50]")
        ax.legend()
    fig.suptitle(f"increment {tag}: profiles across the band")
    fig.savefig(os.path.join(d, f"profiles_{tag}.png"), dpi=110)
    plt.close(fig)


def rose(d, tag):
    path = os.path.join(d, f"rose_{tag}.csv")
    if not os.path.exists(path):
        return
    r = read_csv(path)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5), subplot_kw={"projection": "polar"}, constrained_layout=True)
    for region, style in (("band", "r"), ("outside", "b")):
        rows = [x for x in r if x["region"] == region]
        if not rows:
            continue
        th, ph, fd = col(rows, "theta_deg"), col(rows, "phi_deg"), col(rows, "force_density")
        # Against the angle from the vertical (mean over azimuth), drawn as a rose in a vertical plane.
        ths = np.unique(th)
        m = np.array([np.nanmean(fd[th == t]) for t in ths])
        ang = np.radians(np.concatenate([ths, 180 - ths[::-1], 180 + ths, 360 - ths[::-1]]))
        axes[0].plot(np.append(ang, ang[0]), np.append(np.concatenate([m, m[::-1], m, m[::-1]]), m[0]), style, label=region)
        phs = np.unique(ph)
        a = np.array([np.nansum(fd[ph == q]) for q in phs])
        axes[1].plot(np.radians(np.append(phs, phs[0])), np.append(a, a[0]), style, label=region)
    axes[0].set_theta_zero_location("N")
    axes[0].set_title("force density vs angle from vertical")
    axes[1].set_title("force density vs azimuth (from +x)")
    for ax in axes:
        ax.legend(loc="lower right")
    fig.suptitle(f"increment {tag}: contact force directions per unit volume and solid angle")
    fig.savefig(os.path.join(d, f"rose_{tag}.png"), dpi=110)
    plt.close(fig)


def strong(d, tag):
    path = os.path.join(d, f"strong_section_{tag}.csv")
    if not os.path.exists(path):
        return
    s = read_csv(path)
    if not s:
        return
    fig, ax = plt.subplots(figsize=(5, 8), constrained_layout=True)
    f = col(s, "force")
    for r, w in zip(s, f):
        ax.plot([float(r["ua"]), float(r["ub"])], [float(r["za"]), float(r["zb"])], "r-" if r["in_band"] == "1" else "k-",
                lw=0.6 * w, solid_capstyle="round")
    ax.set_aspect("equal")
    ax.set_xlabel("distance along the dip direction")
    ax.set_ylabel("z")
    ax.set_title(f"{tag}\nstrong chains (> mean force) in the section\nwidth ~ force, red: in the band", fontsize=10)
    fig.savefig(os.path.join(d, f"strong_{tag}.png"), dpi=110)
    plt.close(fig)


def inclination(d, bands):
    e = col(bands, "axial_strain_to")
    if np.all(np.isnan(e)):
        e = np.arange(len(bands), dtype=float)
        xl = "increment"
    else:
        xl = "axial strain at the end of the increment"
    inc = col(bands, "inclination_deg")
    kinds = [b["kind"] for b in bands]
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for kind, mk in (("single", "o"), ("x", "^"), ("cone", "s")):
        k = np.array([q == kind for q in kinds])
        if k.any():
            ax.plot(e[k], inc[k], mk, label=kind)
    mpath = os.path.join(d, "macroscopic.json")
    if os.path.exists(mpath):
        m = json.load(open(mpath))
        for key, name, ls in (("mohr_coulomb_band_deg", "Mohr-Coulomb 45 + phi/2", "--"),
                              ("roscoe_band_deg", "Roscoe 45 + psi/2", ":"), ("arthur_band_deg", "Arthur", "-.")):
            if m.get(key) is not None:
                ax.axhline(m[key], ls=ls, color="k", lw=1, label=f"{name} = {m[key]:.1f}")
    ax.set_xlabel(xl)
    ax.set_ylabel("band inclination from horizontal [deg]")
    ax.set_ylim(0, 90)
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(d, "inclination.png"), dpi=110)
    plt.close(fig)


def porosity(d):
    path = os.path.join(d, "porosity.csv")
    if not os.path.exists(path):
        return
    p = read_csv(path)
    if not p:
        return
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for s in sorted(set(r["sphere"] for r in p), key=int):
        rows = [r for r in p if r["sphere"] == s]
        x = col(rows, "axial_strain")
        if np.all(np.isnan(x)):
            x = np.arange(len(rows), dtype=float)
        ax.plot(x, col(rows, "porosity"), "o-", ms=3, label=f"sphere {s} (z = {float(rows[0]['z']):.3g})")
    ax.set_xlabel("axial strain")
    ax.set_ylabel("porosity in the measurement sphere")
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(d, "porosity.png"), dpi=110)
    plt.close(fig)


def main():
    d = sys.argv[1]
    which = sys.argv[2] if len(sys.argv) > 2 else "last"
    bands = read_csv(os.path.join(d, "bands.csv"))
    tags = []
    for b in bands:
        t = f"{b['from']}_{b['to']}"
        if t not in tags:
            tags.append(t)
    for tag in (tags if which == "all" else tags[-1:]):
        section(d, tag, bands)
        horizontal(d, tag, bands)
        profiles(d, tag)
        rose(d, tag)
        strong(d, tag)
    inclination(d, bands)
    porosity(d)


if __name__ == "__main__":
    main()
