#!/usr/bin/python3
"""The PFC3D membrane study's figures for grainlab's two full-size runs (docs/studies/pfc3d-membranes.md).

usage: plot_pfc3d_study.py DEST RUN_A ANALYSIS_A RUN_B ANALYSIS_B

RUN_*: output folders of examples/triaxial_pfc3d_study_a.toml and _b.toml; ANALYSIS_*: their
`grainlab analyze --spheres examples/pfc3d_spheres_*.csv` folders (for porosity.csv). Writes to DEST:
  response.png     deviatoric stress sigma_axial - cell pressure [MPa] and volumetric strain
                   against axial strain, both methods, with the study's peaks (its Figs 5 and 18)
  porosity_a.png   porosity in the 9 measurement spheres of method (a) (the study's Fig. 7)
  porosity_b.png   porosity in the 13 of method (b) (Fig. 20)
  sections_<m>_<stage>.png  the effective strain (and eps_s) in the study's sections since the start
                   of shearing at its stages 5.5 % and 8.8 % (Figs 9-15 and 22-28), from the
                   analysis increment ending nearest each stage (`--cumulative`)
  membrane.png     what the membrane let through: grains outside it (history.csv grains_outside),
                   grains removed on leaving the domain (lost.csv, cumulative), and the largest
                   overlap [mm], against axial strain
  response.json    per method: the peak deviator [Pa] and the axial strain there, the volumetric
                   strain at the end, the cell pressure [Pa], grains outside the membrane and lost
                   at the end, the largest overlap while shearing [m]
"""
import bisect
import csv
import json
import os
import sys

import importlib.util

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

_spec = importlib.util.spec_from_file_location("plot_analysis", os.path.join(os.path.dirname(__file__), "plot_analysis.py"))
pa = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pa)

# The study's peaks: (deviatoric stress [MPa], axial strain [%]).
PAPER_PEAK = {"a": (0.487, 7.0), "b": (1.08, 6.8)}
# The axial strains at which the study shows its maps (its text names 5.5 % and 8.8 %).
STAGES = (0.055, 0.088)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(l for l in f if not l.startswith("#")))


def shear_response(run):
    """Axial strain, deviator sigma_axial - cell pressure [Pa], volumetric strain (compression +)
    over the shear rows of RUN/history.csv, and the cell pressure (sigma_axial over the
    stress_ratio_cell column)."""
    rows = [r for r in read_csv(os.path.join(run, "history.csv"))
            if r.get("stage") in ("shear", "done") and r["axial_strain"] != ""]
    if not rows:
        raise SystemExit(f"{run}/history.csv: no shear rows")
    cell = [float(r["sigma_axial"]) / float(r["stress_ratio_cell"]) for r in rows if float(r["stress_ratio_cell"]) > 0]
    p = sorted(cell)[len(cell) // 2]
    ea = [float(r["axial_strain"]) for r in rows]
    q = [float(r["sigma_axial"]) - p for r in rows]
    ev = [float(r["volumetric_strain"]) for r in rows]
    return ea, q, ev, p


def escapes(run):
    """Over the shear rows: axial strain, grains outside the membrane (0 if the column is absent),
    grains lost so far (lost.csv rows up to the row's step), largest overlap [m]."""
    rows = [r for r in read_csv(os.path.join(run, "history.csv"))
            if r.get("stage") in ("shear", "done") and r["axial_strain"] != ""]
    path = os.path.join(run, "lost.csv")
    lost_steps = sorted(int(r["step"]) for r in read_csv(path)) if os.path.exists(path) else []
    ea = [float(r["axial_strain"]) for r in rows]
    outside = [int(r.get("grains_outside") or 0) for r in rows]
    lost = [bisect.bisect_right(lost_steps, int(r["step"])) for r in rows]
    overlap = [float(r.get("max_overlap") or 0) for r in rows]
    return ea, outside, lost, overlap


def summary(run):
    ea, q, ev, p = shear_response(run)
    k = max(range(len(q)), key=q.__getitem__)
    _, outside, lost, overlap = escapes(run)
    return {"peak_deviator_pa": q[k], "axial_strain_at_peak": ea[k], "volumetric_strain_end": ev[-1],
            "axial_strain_end": ea[-1], "cell_pressure_pa": p, "grains_outside_end": outside[-1],
            "lost_end": lost[-1], "max_overlap_m": max(overlap)}


def membrane(runs):
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 6.5), sharex=True, constrained_layout=True)
    for (m, run), colour in zip(runs.items(), ("tab:blue", "tab:red")):
        ea, outside, lost, overlap = escapes(run)
        e = [100 * x for x in ea]
        a.plot(e, outside, color=colour, label=f"({m}) outside the membrane")
        a.plot(e, lost, color=colour, ls="--", label=f"({m}) left the domain (removed)")
        b.plot(e, [1e3 * x for x in overlap], color=colour, label=f"method ({m})")
    a.set_ylabel("grains")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    b.set_ylabel("largest overlap [mm]")
    b.set_xlabel("axial strain [%]")
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    return fig


def response(runs):
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 7.5), sharex=True, constrained_layout=True)
    for (m, run), colour in zip(runs.items(), ("tab:blue", "tab:red")):
        ea, q, ev, _ = shear_response(run)
        a.plot([100 * e for e in ea], [x / 1e6 for x in q], color=colour, label=f"grainlab, method ({m})")
        pq, pe = PAPER_PEAK[m]
        a.plot([pe], [pq], "o", mfc="none", color=colour, ms=9, label=f"the study's peak, ({m})")
        b.plot([100 * e for e in ea], [100 * e for e in ev], color=colour, label=f"method ({m})")
    a.set_ylabel(r"deviatoric stress $\sigma_{axial} - \sigma_{cell}$ [MPa]")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    b.axhline(0, color="k", lw=0.5)
    b.set_ylabel("volumetric strain [%] (compression +)")
    b.set_xlabel("axial strain [%]")
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    return fig


def porosity(analysis, method):
    rows = read_csv(os.path.join(analysis, "porosity.csv"))
    spheres = sorted(set(int(r["sphere"]) for r in rows))
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for s in spheres:
        mine = sorted((float(r["axial_strain"]), float(r["porosity"])) for r in rows if int(r["sphere"]) == s
                      and r["axial_strain"] != "")
        ax.plot([100 * e for e, _ in mine], [n for _, n in mine], marker=".", label=f"({s})")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("porosity in the measurement sphere [-]")
    ax.set_title(f"method ({method}): measurement spheres (examples/pfc3d_spheres_{method}.csv)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return fig


def stage_tags(analysis):
    """For each of STAGES: (stage, the bands.csv increment tag whose axial_strain_to is nearest)."""
    bands = pa.read_csv(os.path.join(analysis, "bands.csv"))
    ends = {}
    for b in bands:
        if b["axial_strain_to"] != "":
            ends[f"{b['from']}_{b['to']}"] = float(b["axial_strain_to"])
    if not ends:
        raise SystemExit(f"{analysis}/bands.csv: no increment with an axial strain")
    return bands, [(e, min(ends, key=lambda t: abs(ends[t] - e))) for e in STAGES]


def stage_sections(analysis, method, dest, dpi=50):
    """Writes sections_<method>_<stage in %>.png for the study's stages; returns their names."""
    bands, tags = stage_tags(analysis)
    names = []
    for e, tag in tags:
        fig = pa.sections(analysis, tag, bands)
        name = f"sections_{method}_{100 * e:.1f}.png"
        fig.savefig(os.path.join(dest, name), dpi=dpi)
        plt.close(fig)
        names.append(name)
    return names


def main():
    if len(sys.argv) != 6:
        raise SystemExit(__doc__)
    dest, run_a, ana_a, run_b, ana_b = sys.argv[1:]
    os.makedirs(dest, exist_ok=True)
    runs = {"a": run_a, "b": run_b}
    response(runs).savefig(os.path.join(dest, "response.png"), dpi=120)
    membrane(runs).savefig(os.path.join(dest, "membrane.png"), dpi=120)
    for m, ana in (("a", ana_a), ("b", ana_b)):
        porosity(ana, m).savefig(os.path.join(dest, f"porosity_{m}.png"), dpi=120)
        stage_sections(ana, m, dest)
    with open(os.path.join(dest, "response.json"), "w") as f:
        json.dump({m: summary(r) for m, r in runs.items()}, f, indent=2)


if __name__ == "__main__":
    main()
