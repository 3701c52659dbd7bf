#!/usr/bin/python3
"""Figures of a shear cell analysis folder (`grainlab analyze` of a [shear_cell] run or of scan
tables with --angles; docs/analysis.md#the-torsional-shear-cell), like the micro-shear-tester
study's figures 5, 6 and 8:
  density_profiles.png  axial n(z) and radial n(r - R), first and last snapshot, smallest width
  density_maps.png      n(r - R, z) of the first and last snapshot, largest width
  solid_fraction.png    the slab's solid fraction against the shear angle
  band.png              v(z) per radial bin with the erf fits (last increment), z_sb +- w_sb
                        against r - R (mean over the increments of the second half of the
                        shear), and z_sb, 2 w_sb (whole section) against the shear angle
Lengths are in the input's unit x 1e3 (mm for a run, whose frames are in m).
Usage: plot_shear_cell.py ANALYSIS_DIR"""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MM = 1e3  # m -> mm


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fnum(s):
    return float(s) if s not in ("", None) else math.nan


def erf_band(z, z_sb, w_sb):
    return 0.5 - 0.5 * math.erf((z - z_sb) / w_sb)


def snapshots_of(prof):
    names = []
    for r in prof:
        if r["snapshot"] not in names:
            names.append(r["snapshot"])
    return names


def cell_radius(radial):
    return max(fnum(r["r"]) for r in radial)


def plot_profiles(d):
    axial, radial = rows(os.path.join(d, "profiles_axial.csv")), rows(os.path.join(d, "profiles_radial.csv"))
    names = snapshots_of(axial)
    w = min(fnum(r["w"]) for r in axial)
    R = cell_radius(radial)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for name, style in ((names[0], "--"), (names[-1], "-")):
        sel = [r for r in axial if r["snapshot"] == name and fnum(r["w"]) == w]
        ang = fnum(sel[0]["angle_deg"]) if sel else math.nan
        a1.plot([fnum(r["z"]) * MM for r in sel], [fnum(r["number_density"]) / MM**3 for r in sel], style,
                label=f"{name} ({ang:.1f}°)")
        sel = [r for r in radial if r["snapshot"] == name and fnum(r["w"]) == w]
        a2.plot([(fnum(r["r"]) - R) * MM for r in sel], [fnum(r["number_density"]) / MM**3 for r in sel], style,
                label=f"{name} ({ang:.1f}°)")
    a1.set_xlabel("z above the lower vanes [mm]")
    a1.set_ylabel("number density [1/mm³]")
    a1.set_title(f"axial, w = {w * MM * 1e3:.1f} µm", fontsize=9)
    a2.set_xlabel("r − R [mm]")
    a2.set_ylabel("number density [1/mm³]")
    a2.set_title("radial, over the slab", fontsize=9)
    for a in (a1, a2):
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "density_profiles.png"), dpi=150)
    plt.close(fig)


def plot_maps(d):
    maps = sorted(glob.glob(os.path.join(d, "maps_*.csv")), key=lambda p: float(os.path.basename(p)[5:-4])
                  if os.path.basename(p)[5:-4].replace(".", "").isdigit() else 0)
    if not maps:
        return
    fig, axes = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 4), squeeze=False)
    for ax, p in zip(axes[0], maps):
        m = rows(p)
        w = max(fnum(r["w"]) for r in m)
        sel = [r for r in m if fnum(r["w"]) == w]
        rs = sorted({fnum(r["r"]) for r in sel})
        zs = sorted({fnum(r["z"]) for r in sel})
        R = max(rs)
        grid = [[math.nan] * len(rs) for _ in zs]
        ri = {v: k for k, v in enumerate(rs)}
        zi = {v: k for k, v in enumerate(zs)}
        for r in sel:
            grid[zi[fnum(r["z"])]][ri[fnum(r["r"])]] = fnum(r["number_density"]) / MM**3
        im = ax.imshow(grid, origin="lower", aspect="auto",
                       extent=[(rs[0] - R) * MM, 0, zs[0] * MM, zs[-1] * MM], cmap="viridis")
        fig.colorbar(im, ax=ax, label="number density [1/mm³]")
        ax.set_xlabel("r − R [mm]")
        ax.set_ylabel("z above the lower vanes [mm]")
        ax.set_title(f"{os.path.basename(p)[5:-4]}, w = {w * MM * 1e3:.1f} µm", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "density_maps.png"), dpi=150)
    plt.close(fig)


def plot_solid_fraction(d):
    s = rows(os.path.join(d, "solid_fraction.csv"))
    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    ax.plot([fnum(r["angle_deg"]) for r in s], [fnum(r["solid_fraction_slab"]) for r in s], "o-")
    ax.set_xlabel("shear angle ωt [°]")
    ax.set_ylabel("solid fraction [-]")
    top = fnum(s[0]["slab_top"]) * MM if s else math.nan
    ax.set_title(f"0 < z < {top:.2f} mm above the lower vanes", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "solid_fraction.png"), dpi=150)
    plt.close(fig)


def plot_band(d):
    band = rows(os.path.join(d, "band.csv"))
    if not band:
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    # (a) the last increment's profiles and fits for a few radial bins
    last = [r for r in band if r["from"] == band[-1]["from"] and r["r_hi"] != "" and r["ok"] == "1"]
    vel = glob.glob(os.path.join(d, "velocity_*.csv"))
    if vel and last:
        v = rows(vel[0])
        pick = last[:: max(1, len(last) // 4)][:4]
        for b in pick:
            lo, hi = fnum(b["r_lo"]), fnum(b["r_hi"])
            pts = [(fnum(g["z"]), fnum(g["v"])) for g in v if lo <= fnum(g["r"]) < hi]
            line, = axes[0].plot([p[1] for p in pts], [p[0] * MM for p in pts], ".", ms=1.5, alpha=0.4)
            zs = sorted(p[0] for p in pts)
            if zs:
                zz = [zs[0] + (zs[-1] - zs[0]) * k / 100 for k in range(101)]
                axes[0].plot([erf_band(z, fnum(b["z_sb"]), fnum(b["w_sb"])) for z in zz], [z * MM for z in zz], "-",
                             c=line.get_color(), label=f"r {lo * MM:.2f}–{hi * MM:.2f} mm")
        axes[0].set_xlim(-0.3, 1.3)
        axes[0].legend(fontsize=7)
    axes[0].set_xlabel("v = (ω_upper − ω) / (ω_upper − ω_lower) [-]")
    axes[0].set_ylabel("z above the lower vanes [mm]")
    axes[0].set_title(f"increment {band[-1]['from']}–{band[-1]['to']}", fontsize=9)
    # (b) z_sb +- w_sb against r - R over the second half of the shear
    angles = sorted({fnum(r["angle_to_deg"]) for r in band})
    steady = [r for r in band if fnum(r["angle_to_deg"]) >= 0.5 * angles[-1] and r["r_hi"] != "" and r["ok"] == "1"]
    if steady:
        R = max(fnum(r["r_hi"]) for r in band if r["r_hi"] != "")
        bins = sorted({(fnum(r["r_lo"]), fnum(r["r_hi"])) for r in steady})
        x, zc, wc = [], [], []
        for lo, hi in bins:
            sel = [r for r in steady if fnum(r["r_lo"]) == lo]
            x.append((0.5 * (lo + hi) - R) * MM)
            zc.append(sum(fnum(r["z_sb"]) for r in sel) / len(sel) * MM)
            wc.append(sum(fnum(r["w_sb"]) for r in sel) / len(sel) * MM)
        axes[1].plot(x, zc, "k-", label="z_sb")
        axes[1].fill_between(x, [a - b for a, b in zip(zc, wc)], [a + b for a, b in zip(zc, wc)], alpha=0.3, label="z_sb ± w_sb")
        axes[1].legend(fontsize=7)
    axes[1].set_xlabel("r − R [mm]")
    axes[1].set_ylabel("z [mm]")
    axes[1].set_title("the band, second half of the shear", fontsize=9)
    # (c) the whole section's band against the shear angle
    whole = [r for r in band if r["r_hi"] == "" and r["ok"] == "1"]
    if whole:
        a = [fnum(r["angle_to_deg"]) for r in whole]
        axes[2].plot(a, [fnum(r["z_sb"]) * MM for r in whole], "o-", label="z_sb")
        axes[2].plot(a, [2 * fnum(r["w_sb"]) * MM for r in whole], "s-", label="2 w_sb")
        axes[2].legend(fontsize=7)
    axes[2].set_xlabel("shear angle ωt [°]")
    axes[2].set_ylabel("[mm]")
    axes[2].set_title("whole section", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "band.png"), dpi=150)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    plot_profiles(d)
    plot_maps(d)
    plot_solid_fraction(d)
    plot_band(d)


if __name__ == "__main__":
    main()
