#!/usr/bin/env bash
# The three level-set contact laws on one smaller specimen: examples/triaxial_lsdem_study.toml
# at GRAINS grains (default 2,000, mould radius scaled with GRAINS^(1/3): 10 D50 across), grown
# and sheared to STRAIN (default 0.15) once with each of contact.levelset = "node_springs" (the
# study's law), "node_volume" and "equivalent_sphere", on 2 threads, one after the other.
# usage: bench/run_lsdem_laws.sh [GRAINS] [STRAIN]
# The membrane's 0.22 mm spheres (the study's) on this narrow specimen carry ~12 % of the cell
# pressure in hoop compression: sigma_radial settles at ~0.88 p, so the isotropic stage's
# tolerance is widened to 0.15 here (the 20,000-grain example's 0.08 holds there).
# Writes bench/results/lsdem-laws-<host>.csv (peak stress ratio and its strain, volumetric
# strain at the end, porosity at the start of shearing, wall time per stage and per grain-step)
# and lsdem-laws-<host>.png (stress ratio and volumetric strain against axial strain).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
GRAINS=${1:-2000}
STRAIN=${2:-0.15}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_lsdem_laws}
mkdir -p "$WORK" "$ROOT/bench/results"
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
HOST=$(hostname)
read -r R < <(/usr/bin/python3 -c "print(0.00375 * ($GRAINS / 20000) ** (1 / 3))")
for law in node_springs node_volume equivalent_sphere; do
  echo "$law: $GRAINS grains to axial strain $STRAIN (2 threads)"
  rm -rf "$WORK/$law"
  "$GL" run "$ROOT/examples/triaxial_lsdem_study.toml" -o "$WORK/$law" -q -j 2 --set "contact.levelset=\"$law\"" \
    --set "generate.0.count=$GRAINS" --set "generate.0.cylinder_radius=$R" --set "wall.mould.radius=$R" \
    --set "triaxial.target_axial_strain=$STRAIN" --set "triaxial.frame_every_strain=0" --set "output.frame_every=0" \
    --set "triaxial.tolerance=0.15"
done

/usr/bin/python3 - "$WORK" "$ROOT/bench/results/lsdem-laws-$HOST" "$GRAINS" <<'PY'
import csv, json, platform, sys, time
work, out, grains = sys.argv[1], sys.argv[2], int(sys.argv[3])
laws = ["node_springs", "node_volume", "equivalent_sphere"]
rows, curves = [], {}
for law in laws:
    hist = list(csv.DictReader(l for l in open(f"{work}/{law}/history.csv") if not l.startswith("#")))
    shear = [r for r in hist if r["stage"] in ("shear", "done")]
    info = json.load(open(f"{work}/{law}/run.json"))
    st = info["triaxial_stages"]
    peak = max(shear, key=lambda r: float(r["stress_ratio_cell"]))
    sh = st.get("shear", {"steps": 0, "wall_time": 0})
    rows.append(dict(law=law, porosity_start=float(shear[0]["porosity"]), peak_stress_ratio=float(peak["stress_ratio_cell"]),
                     axial_strain_at_peak=float(peak["axial_strain"]), final_axial_strain=float(shear[-1]["axial_strain"]),
                     final_volumetric_strain=float(shear[-1]["volumetric_strain"]),
                     preparation_s=sum(s["wall_time"] for k, s in st.items() if k not in ("shear", "done")),
                     shear_s=sh["wall_time"], shear_steps=sh["steps"],
                     us_per_grain_step=1e6 * sh["wall_time"] / max(sh["steps"], 1) / grains))
    curves[law] = [(float(r["axial_strain"]), float(r["stress_ratio_cell"]), float(r["volumetric_strain"])) for r in shear]
with open(out + ".csv", "w") as f:
    f.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {platform.machine()}; {grains} grains, 2 threads\n")
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
for r in rows:
    print(r)
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for law, c in curves.items():
        a.plot([x[0] * 100 for x in c], [x[1] for x in c], label=law)
        b.plot([x[0] * 100 for x in c], [-x[2] * 100 for x in c], label=law)
    a.set_xlabel("axial strain [%]"); a.set_ylabel("stress ratio sigma_1 / sigma_3 (cell)"); a.legend()
    b.set_xlabel("axial strain [%]"); b.set_ylabel("volumetric strain, dilation positive [%]")
    fig.suptitle(f"{grains} sand grains, the three level-set contact laws")
    fig.tight_layout()
    fig.savefig(out + ".png", dpi=110)
except ImportError:
    print("no matplotlib: no figure")
print("wrote", out + ".csv")
PY
