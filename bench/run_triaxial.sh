#!/usr/bin/env bash
# Triaxial benchmark: wall time per 1 % axial strain, split by stage, for the YADE peer's
# 10,000 spheres (bench/triaxial/spheres_10k.toml) with the bonded membrane and with the rigid
# servo-controlled mould, and YADE's TriaxialStressController test on the same spheres
# (../shared/bench/peers/triaxial: six rigid walls, same law, friction, pressure, strain rate
# and time step), one and two threads, on this machine, in the same run.
# usage: bench/run_triaxial.sh [STRAIN]     (axial strain sheared, default 0.03)
# Writes bench/results/triaxial-<host>.csv. Each grainlab run is repeated REPEAT times (default
# 3, alternating thread counts) and the run with the fastest shear stage counts: the machines are
# shared and noisy, and interference only ever makes a run slower. YADE=0 skips the peer and
# keeps the YADE row of the previous CSV (with its date). LEVELSET=1 adds 2,000 level-set grains
# + membrane (bench/triaxial/levelset_2000.toml, 2 threads, 2 % axial strain, once; about 30
# minutes).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
PEER=$SHARED/bench/peers/triaxial
STRAIN=${1:-0.03}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_triaxial}
RUN_YADE=${YADE:-1}
RUN_LEVELSET=${LEVELSET:-0}
REPEAT=${REPEAT:-3}
mkdir -p "$WORK" "$ROOT/bench/results"
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
OUTCSV=$ROOT/bench/results/triaxial-$(hostname).csv

# The rigid variant: the same file without the membrane table.
sed -e '/^\[triaxial.membrane\]/,$d' -e 's/^compaction_friction = 0.0/compaction_friction = 0.0\nconfinement = "rigid"/' \
  "$ROOT/bench/triaxial/spheres_10k.toml" > "$WORK/rigid_10k.toml"
cp "$ROOT/bench/triaxial/spheres_10k.toml" "$WORK/membrane_10k.toml"
rm -rf "$WORK"/membrane_[12]_r* "$WORK"/rigid_[12]_r*
for rep in $(seq "$REPEAT"); do
  for variant in membrane rigid; do
    for t in 1 2; do
      echo "grainlab, $variant, $t thread(s), run $rep of $REPEAT"
      "$GL" run "$WORK/${variant}_10k.toml" -o "$WORK/${variant}_${t}_r$rep" -q -j $t --set triaxial.target_axial_strain=$STRAIN
    done
  done
done

if [ "$RUN_LEVELSET" = 1 ]; then
  echo "grainlab, 2,000 level-set grains + membrane, 2 threads"
  "$GL" run "$ROOT/bench/triaxial/levelset_2000.toml" -o "$WORK/levelset_2" -q -j 2
fi

if [ "$RUN_YADE" = 1 ]; then
  command -v yade >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; }
  if [ ! -f "$WORK/iso_10k.yade.bz2" ]; then
    echo "YADE: isotropic compaction of 10,000 spheres (one thread)"
    (cd "$WORK" && yade -n -x -j1 "$PEER/triax_prep.py" 10000 iso_10k.yade.bz2 0 0.05 > yade_prep.log 2>&1)
  fi
  echo "YADE: shearing to $STRAIN (one thread)"
  (cd "$WORK" && yade -n -x -j1 "$PEER/triax_shear.py" iso_10k.yade.bz2 5 "$STRAIN" 3600 shear_10k.csv > yade_shear.log 2>&1)
fi

/usr/bin/python3 - "$WORK" "$OUTCSV" "$STRAIN" "$RUN_YADE" "$REPEAT" <<'PY'
import csv, glob, json, os, platform, sys, time
work, out, strain, run_yade, repeat = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4] == "1", int(sys.argv[5])
old_yade = []  # YADE=0 keeps the peer's row of the last CSV, with the date it was measured
if not run_yade and os.path.exists(out):
    lines = open(out).read().splitlines()
    stamp_line = lines[0].lstrip("# ") if lines and lines[0].startswith("#") else "an earlier run"
    old_yade = [dict(r, note=f"kept from: {stamp_line}") for r in csv.DictReader(l for l in lines if not l.startswith("#"))
                if r["code"] == "yade"]
def shear_time(folder):
    return json.load(open(f"{folder}/run.json"))["triaxial_stages"]["shear"]["wall_time"]
rows = []
runs = [(v, t, min(glob.glob(f"{work}/{v}_{t}_r*"), key=shear_time)) for v in ("membrane", "rigid") for t in (1, 2)]
if os.path.exists(f"{work}/levelset_2/run.json"):
    runs.append(("levelset_membrane", 2, f"{work}/levelset_2"))
for variant, t, folder in runs:
    info = json.load(open(f"{folder}/run.json"))
    st = info["triaxial_stages"]
    with open(f"{folder}/history.csv") as f:
        hist = list(csv.DictReader(l for l in f if not l.startswith("#")))
    shear = [r for r in hist if r["stage"] in ("shear", "done")]
    sheared = float(shear[-1]["axial_strain"])
    rows.append(dict(code="grainlab", variant=variant, threads=t, particles=info["particles"],
                     compaction_s=st["compaction"]["wall_time"], isotropic_s=st["isotropic"]["wall_time"],
                     shear_s=st["shear"]["wall_time"], shear_steps=st["shear"]["steps"],
                     sec_per_percent=st["shear"]["wall_time"] / (100 * sheared),
                     steps_per_percent=st["shear"]["steps"] / (100 * sheared),
                     peak_stress_ratio=max(float(r["stress_ratio"]) for r in shear),
                     inertial_number=max(float(r["inertial_number"]) for r in shear),
                     note=f"best shear of {repeat}" if variant != "levelset_membrane" else "one run"))
if run_yade:
    marks = list(csv.DictReader(open(f"{work}/shear_10k.csv")))[1:]
    wall = sum(float(m["wall_since_last_s"]) for m in marks)
    steps = sum(int(m["steps_since_last"]) for m in marks)
    prep = next((l for l in open(f"{work}/yade_prep.log") if l.startswith("PREP_RESULT")), "")
    rows.append(dict(code="yade", variant="rigid", threads=1, particles=10000, compaction_s="", isotropic_s="",
                     shear_s=wall, shear_steps=steps, sec_per_percent=wall / len(marks),
                     steps_per_percent=steps / len(marks),
                     peak_stress_ratio=max(float(m["sa"]) / (0.5 * (float(m["s1"]) + float(m["s3"]))) for m in marks),
                     inertial_number="", note="one run"))
rows += old_yade
stamp = time.strftime("%Y-%m-%d %H:%M")
with open(out, "w", newline="") as f:
    f.write(f"# bench/run_triaxial.sh {strain} on {platform.node()}, {stamp}, REPEAT={repeat}\n")
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
for r in rows:
    print(f"{r['code']:9s} {r['variant']:9s} {r['threads']}T  {float(r['sec_per_percent']):.3g} s per 1 % "
          f"({float(r['steps_per_percent']):.0f} steps), shear {float(r['shear_s']):.3g} s ({r['note']})")
yade = [r for r in rows if r["code"] == "yade"]
if yade:
    for r in rows:
        if r["code"] == "grainlab" and r["variant"] == "rigid":
            print(f"rigid, {r['threads']}T: {float(yade[0]['sec_per_percent']) / r['sec_per_percent']:.1f}x faster than YADE (1T)")
g = {(r["variant"], r["threads"]): r["sec_per_percent"] for r in rows if r["code"] == "grainlab"}
for v in ("membrane", "rigid"):
    print(f"{v}: 1 -> 2 threads per 1 % axial strain {g[(v, 1)] / g[(v, 2)]:.2f}x")
PY
