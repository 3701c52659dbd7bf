#!/usr/bin/python3
"""Figures of `grainlab analyze` from the tables it wrote in DIR (matplotlib, Debian's python3).

usage: plot_analysis.py DIR [last|all]

Per increment FROM_TO (the last one, or all):
  section_FROM_TO.png    band-aligned vertical section: grains within one D50 of it, coloured by
                         eps_s, by rotation and by porosity, with the band's trace
  sections_FROM_TO.png   eps_s and effective strain in the vertical sections through the axis along x
                         and along y, and in transverse sections at 1/4, 3/8, 1/2, 5/8 and 3/4 of
                         the height (the PFC3D membrane study's maps)
  profiles_FROM_TO.png   eps_s and rotation against distance from the band's centre surface
  rose_FROM_TO.png       contact-force density against direction, in and outside the band
  strong_FROM_TO.png     strong force chains (above the mean force) in the section
  histograms_FROM_TO.png eps_s and rotation inside and outside the band volume
Over all increments:
  inclination.png        band inclination against axial strain, with the Mohr-Coulomb, Roscoe
                         and Arthur angles of the macroscopic response and, per increment, the
                         Mohr-Coulomb and Roscoe angles of the band volume (stress.csv)
  orientation.png        band orientation and the top platen's lateral motion per increment
  regions.png            per increment, in the band volume and outside it: the inclination of
                         sigma_1 from horizontal and the stress ratio sigma_1 / sigma_3
  porosity.png           porosity in the measurement spheres against axial strain

Strains are shown in %, lengths in mm for a run's frames (metres) and in the input's own unit
for grain tables (analyze does not record it). Each figure comes from a function that returns
it, so tests can inspect it; main() saves them.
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
from matplotlib.ticker import MaxNLocator  # noqa: E402

EPS_S = "deviatoric strain $\\varepsilon_s$ over the increment [%]"


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(l for l in f if not l.startswith("#")))


def read_csv_if(path):
    """The rows of path, or none if it is not there (an older analysis, or no contacts)."""
    return read_csv(path) if os.path.exists(path) else []


def strain_axis(bands):
    """Per bands.csv row: the axial strain at the increment's end in %, or the increment's
    number when the frames carry no strain (grain tables); and the axis label."""
    e = col(bands, "axial_strain_to") * 100
    if not np.all(np.isnan(e)):
        return e, "axial strain at the end of the increment [%]"
    tags = tags_of(bands)
    return (np.array([float(tags.index(f"{b['from']}_{b['to']}")) for b in bands]),
            "increment [number, from 0]")


def col(rows, name):
    return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])


def band_rows(bands, tag):
    f, t = tag.split("_", 1)
    return [b for b in bands if b["from"] == f and b["to"] == t]


def tags_of(bands):
    return list(dict.fromkeys(f"{b['from']}_{b['to']}" for b in bands))


def length_unit(d):
    """(label, factor from the tables' lengths to it), from macroscopic.json: a run's frames are
    in metres (shown in mm); grain tables keep their own unit, which analyze cannot know."""
    try:
        with open(os.path.join(d, "macroscopic.json")) as f:
            unit = json.load(f).get("length_unit")
    except (OSError, ValueError):
        unit = None
    return ("mm", 1e3) if unit == "m" else ("input length unit", 1.0)


def strain_range(row):
    a, b = (float(row[k]) if row[k] != "" else math.nan for k in ("axial_strain_from", "axial_strain_to"))
    n = 2 if abs(b - a) < 0.001 else 1  # increments below 0.1 % need the second decimal
    if math.isfinite(a) and math.isfinite(b):
        return f"axial strain {100 * a:.{n}f}–{100 * b:.{n}f} %"
    if math.isfinite(b):  # the increment starts before shearing
        return f"axial strain up to {100 * b:.1f} %"
    return "axial strain n/a"


def title(row):
    return f"increment {row['from']} → {row['to']}, {strain_range(row)}"


def band_trace(ax, row, u, scale):
    """The band plane's trace in the section (its u origin is on the plane)."""
    if row["kind"] in ("single", "x") and row["nz"] != "":
        nh, nz, cz = math.hypot(float(row["nx"]), float(row["ny"])), float(row["nz"]), float(row["cz"]) * scale
        if nz > 1e-9:
            uu = np.array([np.nanmin(u), np.nanmax(u)])
            ax.plot(uu, cz - nh / nz * uu, "r--", lw=1, label="band plane")
            ax.legend(loc="upper right")


def section(d, tag, bands):
    unit, s = length_unit(d)
    g = read_csv(os.path.join(d, f"grains_{tag}.csv"))
    row = band_rows(bands, tag)[0]
    d50 = float(row["d50"])
    u, z, sd = col(g, "section_u") * s, col(g, "z") * s, col(g, "section_d")
    keep = np.abs(sd) < d50
    fields = [("eps_s", 100, EPS_S), ("rotation_deg", 1, "rotation over the increment [deg]"),
              ("porosity", 1, "Laguerre cell porosity [-]")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 6), constrained_layout=True)
    for ax, (name, f, label) in zip(axes, fields):
        v = col(g, name)[keep] * f
        if np.all(np.isnan(v)):
            ax.set_axis_off()
            continue
        lo, hi = (np.nanpercentile(v, 1), np.nanpercentile(v, 99)) if name == "porosity" else (0, np.nanpercentile(v, 99))
        sc = ax.scatter(u[keep], z[keep], c=v, s=12, cmap="viridis", vmin=lo, vmax=hi)
        fig.colorbar(sc, ax=ax, label=label)
        band_trace(ax, row, u[keep], s)
        ax.set_aspect("equal")
        ax.locator_params(axis="x", nbins=5)  # long tick labels of unscaled table lengths collide
        ax.set_xlabel(f"distance along the dip direction [{unit}]")
        ax.set_ylabel(f"z [{unit}]")
    fig.suptitle(f"{title(row)}: band-aligned vertical section (|d| < D50 = {d50 * s:.3g} {unit}), band: {row['kind']}")
    return fig


# The PFC3D membrane study's sections (its Figs 9-15): vertical through the axis in x and in y,
# and transverse at these fractions of the height.
SECTION_HEIGHTS = (0.25, 0.375, 0.5, 0.625, 0.75)
SECTION_FIELDS = (("eps_s", EPS_S), ("effective_strain", "effective strain $\\gamma_e$ [%]"))


def section_points(g, plane, d50, height=0.5):
    """Grains of table g (first-frame positions) within D50/2 of a section: plane "x" (the
    vertical plane through the axis along x, y = axis), "y" (x = axis) or "z" (horizontal, at
    `height` of the grains' span). Returns (in-plane coordinates u, v, the mask), u and v
    relative to the axis (x and y in the transverse section; x or y and z in the vertical)."""
    x, y, z = col(g, "x"), col(g, "y"), col(g, "z")
    xc, yc = np.nanmean(x), np.nanmean(y)
    if plane == "x":
        return x - xc, z, np.abs(y - yc) < d50 / 2
    if plane == "y":
        return y - yc, z, np.abs(x - xc) < d50 / 2
    lo, hi = np.nanmin(z), np.nanmax(z)
    return x - xc, y - yc, np.abs(z - (lo + height * (hi - lo))) < d50 / 2


def sections(d, tag, bands):
    """eps_s and the effective strain in the vertical sections along x and y and in the five
    transverse sections: the PFC3D study's maps."""
    unit, s = length_unit(d)
    g = read_csv(os.path.join(d, f"grains_{tag}.csv"))
    row = band_rows(bands, tag)[0]
    d50 = float(row["d50"])
    cuts = [("x", 0.5), ("y", 0.5)] + [("z", h) for h in SECTION_HEIGHTS]
    fig, axes = plt.subplots(len(SECTION_FIELDS), len(cuts), figsize=(24, 8.5), constrained_layout=True,
                             gridspec_kw={"width_ratios": [0.6, 0.6] + [1] * len(SECTION_HEIGHTS)})
    z = col(g, "z")
    # The colour scale: the 99th percentile of the core's grains, off the triangulation's
    # boundary and over 2 D50 inside the outermost grain's distance from the axis. The strains
    # of the boundary are the least certain, and next to a membrane that lets grains through
    # they are hundreds of % and would wash out the band.
    rad = np.hypot(col(g, "x") - np.nanmean(col(g, "x")), col(g, "y") - np.nanmean(col(g, "y")))
    inner = (col(g, "boundary") == 0) & (rad < np.nanmax(rad) - 2 * d50)
    for r, (name, label) in enumerate(SECTION_FIELDS):
        v = col(g, name) * 100
        scale = v[inner & np.isfinite(v)]
        if scale.size == 0:
            scale = v[np.isfinite(v)]
        vmax = np.percentile(scale, 99) if scale.size else 1
        if not vmax > 0:  # a field of zeros: any scale, 0-1 %
            vmax = 1
        for c, (plane, h) in enumerate(cuts):
            ax = axes[r][c]
            u, w, keep = section_points(g, plane, d50, h)
            sc = ax.scatter(u[keep] * s, w[keep] * s, c=v[keep], s=14, cmap="viridis", vmin=0, vmax=vmax)
            ax.set_aspect("equal")
            ax.locator_params(axis="x", nbins=4)
            if plane == "z":
                zh = np.nanmin(z) + h * (np.nanmax(z) - np.nanmin(z))
                ax.set_title(f"z = {zh * s:.4g} {unit} ({h:g} H)")
                ax.set_xlabel(f"x [{unit}]")
                ax.set_ylabel(f"y [{unit}]")
            else:
                ax.set_title(f"vertical, along {plane}")
                ax.set_xlabel(f"{plane} from the axis [{unit}]")
                ax.set_ylabel(f"z [{unit}]")
        fig.colorbar(sc, ax=list(axes[r]), label=label)
    fig.suptitle(f"{title(row)}: sections through the grains' axis (|d| < D50 / 2 = {d50 * s / 2:.3g} {unit}; "
                 "first-frame positions)")
    return fig


def profiles(d, tag, bands):
    p = read_csv(os.path.join(d, f"profiles_{tag}.csv"))
    if not p:  # no band
        return None
    unit, s = length_unit(d)
    row = band_rows(bands, tag)[0]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for band in sorted(set(r["band"] for r in p)):
        rows = [r for r in p if r["band"] == band]
        x = col(rows, "distance_d50")
        axes[0].plot(x, col(rows, "eps_s") * 100, "o-", ms=3, label=f"band {band}")
        axes[1].plot(x, col(rows, "rotation_deg"), "o-", ms=3, label=f"band {band}")
    axes[0].set_ylabel("mean $\\varepsilon_s$ [%]")
    axes[1].set_ylabel("mean rotation [deg]")
    for ax in axes:
        ax.set_xlabel("distance from the band's centre surface [D50]")
        ax.legend()
    fig.suptitle(f"{title(row)}: profiles across the band (D50 = {float(row['d50']) * s:.3g} {unit})")
    return fig


def rose(d, tag, bands):
    path = os.path.join(d, f"rose_{tag}.csv")
    if not os.path.exists(path):  # no contact frames
        return None
    unit, s = length_unit(d)
    # Force per unit volume and solid angle; contacts come only from a run's frames (newtons).
    fu = f"N {unit}$^{{-3}}$ sr$^{{-1}}$" if unit == "mm" else "force / (input length unit$^3$ sr)"
    r = read_csv(path)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5), subplot_kw={"projection": "polar"}, constrained_layout=True)
    for region, style in (("band", "r"), ("outside", "b")):
        rows = [x for x in r if x["region"] == region]
        if not rows:
            continue
        th, ph, fd = col(rows, "theta_deg"), col(rows, "phi_deg"), col(rows, "force_density") / s**3
        # Against the angle from the vertical (mean over azimuth), drawn as a rose in a vertical plane.
        ths = np.unique(th)
        m = np.array([np.nanmean(fd[th == t]) for t in ths])
        ang = np.radians(np.concatenate([ths, 180 - ths[::-1], 180 + ths, 360 - ths[::-1]]))
        axes[0].plot(np.append(ang, ang[0]), np.append(np.concatenate([m, m[::-1], m, m[::-1]]), m[0]), style, label=region)
        phs = np.unique(ph)
        a = np.array([np.nansum(fd[ph == q]) for q in phs])
        axes[1].plot(np.radians(np.append(phs, phs[0])), np.append(a, a[0]), style, label=region)
    axes[0].set_theta_zero_location("N")
    axes[0].set_title(f"mean over azimuth against angle from vertical\nradius: force density [{fu}]", fontsize=10)
    axes[1].set_title(f"sum over polar bins against azimuth (from +x)\nradius: force density [{fu}]", fontsize=10)
    for ax in axes:
        ax.legend(loc="lower right")
    fig.suptitle(f"{title(band_rows(bands, tag)[0])}: contact force directions")
    return fig


def strong(d, tag, bands):
    path = os.path.join(d, f"strong_section_{tag}.csv")
    if not os.path.exists(path):
        return None
    st = read_csv(path)
    if not st:
        return None
    unit, s = length_unit(d)
    fig, ax = plt.subplots(figsize=(5, 8), constrained_layout=True)
    for r in st:
        ax.plot([float(r["ua"]) * s, float(r["ub"]) * s], [float(r["za"]) * s, float(r["zb"]) * s],
                "r-" if r["in_band"] == "1" else "k-", lw=0.6 * float(r["force"]), solid_capstyle="round")
    ax.set_aspect("equal")
    ax.set_xlabel(f"distance along the dip direction [{unit}]")
    ax.set_ylabel(f"z [{unit}]")
    ax.set_title(f"{title(band_rows(bands, tag)[0])}\nstrong chains (> mean force) in the section\n"
                 "line width ∝ force / mean force, red: in the band", fontsize=10)
    return fig


def inclination(d, bands):
    e, xl = strain_axis(bands)
    inc = col(bands, "inclination_deg")
    kinds = np.array([b["kind"] for b in bands])
    fig, ax = plt.subplots(figsize=(9, 4.5), constrained_layout=True)
    for kind, mk in (("single", "o"), ("x", "^"), ("cone", "s")):
        k = kinds == kind
        if k.any():
            ax.plot(e[k], inc[k], mk, label=kind)
    # Increments without a band have no inclination; a mark on the axis keeps them in sight.
    k = kinds == "none"
    if k.any():
        ax.plot(e[k], np.zeros(k.sum()), "x", color="0.4", ms=8, mew=2, clip_on=False, label="no band")
    mpath = os.path.join(d, "macroscopic.json")
    if os.path.exists(mpath):
        with open(mpath) as f:
            m = json.load(f)
        for key, name, ls in (("mohr_coulomb_band_deg", "Mohr-Coulomb 45° + φ/2", "--"),
                              ("roscoe_band_deg", "Roscoe 45° + ψ/2", ":"), ("arthur_band_deg", "Arthur 45° + (φ + ψ)/4", "-.")):
            if m.get(key) is not None:
                ax.axhline(m[key], ls=ls, color="k", lw=1, label=f"{name} = {m[key]:.1f}°")
    # The same angles from the band volume's own stress and strain, increment by increment.
    band = [r for r in read_csv_if(os.path.join(d, "stress.csv")) if r["region"] == "band"]
    if band and "roscoe_deg" in band[0]:
        at = {f"{b['from']}_{b['to']}": x for b, x in zip(bands, e)}
        x = np.array([at.get(f"{r['from']}_{r['to']}", np.nan) for r in band])
        for key, name, mk in (("mohr_coulomb_deg", "Mohr-Coulomb, band volume", "v"), ("roscoe_deg", "Roscoe, band volume", "D")):
            y = col(band, key)
            if np.isfinite(y).any():
                ax.plot(x, y, mk, mfc="none", color="0.3", ms=5, label=name)
    ax.set_xlabel(xl)
    if "number" in xl:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("band inclination from horizontal [deg]")
    ax.set_ylim(0, 90)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))  # outside: clear of the baseline marks
    ax.set_title("band inclination per increment")
    return fig


def histograms(d, tag, bands):
    """eps_s and rotation inside and outside the band volume (the LS-DEM study's Fig. 16c-d)."""
    h = read_csv_if(os.path.join(d, f"histograms_{tag}.csv"))
    fields = [(f, lab, k) for f, lab, k in (("eps_s", EPS_S, 100), ("rotation_deg", "rotation over the increment [deg]", 1))
              if any(r["field"] == f for r in h)]
    if not fields:
        return None
    fig, axes = plt.subplots(1, len(fields), figsize=(5.5 * len(fields), 4.2), constrained_layout=True, squeeze=False)
    for ax, (f, lab, k) in zip(axes[0], fields):
        rows = [r for r in h if r["field"] == f]
        lo, hi = col(rows, "bin_lo") * k, col(rows, "bin_hi") * k
        mid = (lo + hi) / 2
        for region, colour in (("inside", "tab:red"), ("outside", "tab:blue")):
            frac, n = col(rows, f"{region}_fraction"), col(rows, region)
            if not np.isfinite(frac).any():
                continue
            mean = np.nansum(mid * n) / max(np.nansum(n), 1)  # from bin centres: the last bin holds the tail
            ax.stairs(np.nan_to_num(frac), np.append(lo, hi[-1]), color=colour,
                      label=f"{'in the band' if region == 'inside' else 'outside'}: {int(np.nansum(n))} grains, "
                            f"mean ≈ {mean:.3g}")
        ax.set_xlabel(lab)
        ax.set_ylabel("fraction of the region's grains [-]")
        ax.legend(fontsize=8)
    fig.suptitle(f"{title(band_rows(bands, tag)[0])}: inside and outside the band volume")
    return fig


def orientation(d, bands):
    """The band's orientation (the azimuth of its normal, the way it dips) against the top platen's lateral
    motion over each increment (the LS-DEM study's Fig. 15)."""
    if not bands or "platen_azimuth_deg" not in bands[0]:
        return None
    e, xl = strain_axis(bands)
    orient, plat = col(bands, "orientation_deg"), col(bands, "platen_azimuth_deg")
    if not (np.isfinite(orient).any() or np.isfinite(plat).any()):
        return None
    fig, ax = plt.subplots(figsize=(9, 4.5), constrained_layout=True)
    ax.plot(e, orient, "o", label="band orientation (azimuth of the plane's normal, from +x)")
    ax.plot(e, plat, "k+", ms=9, mew=1.5, label="top platen's lateral motion over the increment")
    ax.set_xlabel(xl)
    if "number" in xl:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("azimuth modulo 180 [deg]")
    ax.set_ylim(0, 180)
    ax.legend(fontsize=8)
    ax.set_title("band orientation against the platen's motion")
    return fig


def regions(d, bands):
    """Per increment, in the band volume, outside it and over the specimen: the inclination of
    sigma_1 from horizontal (90 deg: vertical; the LS-DEM study's Fig. 19) and sigma_1/sigma_3."""
    st = read_csv_if(os.path.join(d, "stress.csv"))
    if not st:
        return None
    e, xl = strain_axis(bands)
    at = {f"{b['from']}_{b['to']}": x for b, x in zip(bands, e)}
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for region, style, name in (("band", "r-o", "band volume"), ("outside", "b-s", "outside"), ("specimen", "k:", "specimen")):
        rows = [r for r in st if r["region"] == region]
        if not rows:
            continue
        x = np.array([at.get(f"{r['from']}_{r['to']}", np.nan) for r in rows])
        s1, s3 = col(rows, "sigma1"), col(rows, "sigma3")
        peak = np.array([r.get("band_source") == "peak" for r in rows])
        for ax, y in ((a, 90 - col(rows, "sigma1_inclination_deg")), (b, s1 / np.where(s3 > 0, s3, np.nan))):
            ax.plot(x, y, style, ms=4, label=name)
            if peak.any():  # before the peak, the peak's band stands in for a band not yet formed
                ax.plot(x[peak], y[peak], "o", color="0.6", ms=6, zorder=3)
    if any(r.get("band_source") == "peak" for r in st):
        a.plot([], [], "o", color="0.6", label="the peak's band volume (before the peak)")
    a.set_ylabel("inclination of $\\sigma_1$ from horizontal [deg]")
    b.set_ylabel("stress ratio $\\sigma_1/\\sigma_3$ of the region [-]")
    for ax in (a, b):
        ax.set_xlabel(xl)
        if "number" in xl:
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(fontsize=8)
    fig.suptitle("average stress (Christoffersen) in and outside the band")
    return fig


def porosity(d):
    path = os.path.join(d, "porosity.csv")
    if not os.path.exists(path):
        return None
    p = read_csv(path)
    if not p:
        return None
    unit, s = length_unit(d)
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    strains = True
    for sp in sorted(set(r["sphere"] for r in p), key=int):
        rows = [r for r in p if r["sphere"] == sp]
        x = col(rows, "axial_strain") * 100
        if np.all(np.isnan(x)):
            x, strains = np.arange(len(rows), dtype=float), False
        r0 = rows[0]
        ax.plot(x, col(rows, "porosity"), "o-", ms=3,
                label=f"sphere {sp}: z = {float(r0['z']) * s:.3g} {unit}, radius {float(r0['radius']) * s:.3g} {unit}")
    ax.set_xlabel("axial strain [%]" if strains else "frame [number, from 0]")
    if not strains:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("porosity in the measurement sphere [-]")
    ax.legend(fontsize=8, title="measurement spheres (fixed in space)", title_fontsize=8)
    ax.set_title("porosity in the measurement spheres")
    return fig


def save(fig, path):
    if fig is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)


def main():
    d = sys.argv[1]
    which = sys.argv[2] if len(sys.argv) > 2 else "last"
    bands = read_csv(os.path.join(d, "bands.csv"))
    tags = tags_of(bands)
    for tag in (tags if which == "all" else tags[-1:]):
        for name, make in (("section", section), ("sections", sections), ("profiles", profiles), ("rose", rose),
                           ("strong", strong), ("histograms", histograms)):
            save(make(d, tag, bands), os.path.join(d, f"{name}_{tag}.png"))
    save(inclination(d, bands), os.path.join(d, "inclination.png"))
    save(orientation(d, bands), os.path.join(d, "orientation.png"))
    save(regions(d, bands), os.path.join(d, "regions.png"))
    save(porosity(d), os.path.join(d, "porosity.png"))


if __name__ == "__main__":
    main()
