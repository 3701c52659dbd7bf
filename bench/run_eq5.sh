#!/usr/bin/env bash
# The micro-shear-tester study's contact law (eq. 5) on the 20k dense-sphere benchmark
# packing (bench/spheres/bench_20k.toml): grainlab with eq. 5 (Hertz, damping =
# "viscoelastic", linear tangential, rolling "sds" with the contact-size lever, twisting
# "sds", DMT cohesion) against grainlab's default Hertz-Mindlin law and against LIGGGHTS with
# its closest model (Hertz, tangential history, SJKR cohesion, EPSD2 rolling;
# bench/spheres/in.eq5.ligg), the same packing, time step and steps, in the same run.
# usage: bench/run_eq5.sh [STEPS]   (default 2000; REPEAT runs each, default 3, the fastest counts)
# Prints particle-steps/s and the ratios; writes bench/results/eq5-<host>.csv.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
PEER=$SHARED/bench/peers/spheres
STEPS=${1:-2000}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_eq5}
mkdir -p "$WORK" "$ROOT/bench/results"
command -v liggghts >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts; }
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
OUTCSV=$ROOT/bench/results/eq5-$(hostname).csv
echo "# $(date -u +%FT%TZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(g++ --version | head -1); steps=$STEPS" > "$OUTCSV"
echo "threads,grainlab_default_s,grainlab_eq5_s,liggghts_closest_s,eq5_over_default,liggghts_over_grainlab_eq5,grainlab_eq5_particle_steps_per_s" >> "$OUTCSV"
# eq. 5 on the benchmark's material (E = 1e8 Pa, mu = 0.5): k_t = 2/7 k_n with k_n = 4/3 E_eff r
# (r = 0.5 mm), the study's mu_tor / r_eff = mu, gamma_s giving ~F_c = 4 pi gamma_s R* of a few
# per cent of the spheres' weight.
EQ5=(--set contact.damping='"viscoelastic"' --set contact.tangential='"linear"' --set contact.rolling='"sds"'
     --set contact.rolling_limit='"contact_size"' --set contact.twisting='"sds"' --set contact.cohesion='"dmt"'
     --set material.0.tangential_stiffness=10400 --set material.0.twisting_friction=0.5 --set material.0.surface_energy=1e-4)
best() { /usr/bin/python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }
for t in 1 2; do
  d=(); e=(); l=()
  for rep in $(seq "${REPEAT:-3}"); do
    "$GL" run "$ROOT/bench/spheres/bench_20k.toml" -o "$WORK/default_$t" -q -j $t --set "simulation.steps=$STEPS" \
      --set "load.0.file=$PEER/data/packing_20k.txt"
    d+=("$(/usr/bin/python3 -c "import json; print(json.load(open('$WORK/default_$t/run.json'))['loop_time'])")")
    "$GL" run "$ROOT/bench/spheres/bench_20k.toml" -o "$WORK/eq5_$t" -q -j $t --set "simulation.steps=$STEPS" \
      --set "load.0.file=$PEER/data/packing_20k.txt" "${EQ5[@]}"
    e+=("$(/usr/bin/python3 -c "import json; print(json.load(open('$WORK/eq5_$t/run.json'))['loop_time'])")")
    (cd "$WORK" && mpirun --allow-run-as-root -np $t liggghts -in "$ROOT/bench/spheres/in.eq5.ligg" \
      -var datafile "$PEER/data/packing_20k.data" -var L 0.025 -var Ly 0.025 -var nsteps "$STEPS" > "$WORK/liggghts_$t.log" 2>&1)
    l+=("$(grep -m1 "Loop time" "$WORK/liggghts_$t.log" | awk '{print $4}')")
  done
  bd=$(best "${d[@]}"); be=$(best "${e[@]}"); bl=$(best "${l[@]}")
  /usr/bin/python3 - "$t" "$bd" "$be" "$bl" "$STEPS" "$OUTCSV" "$WORK/eq5_$t/run.json" <<'PY'
import json, sys
t, d, e, l, steps, csv, info = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), sys.argv[6], sys.argv[7]
n = json.load(open(info))["particles"]
print(f"{t} thread(s): grainlab default {d:.2f} s, eq. 5 {e:.2f} s ({n*steps/e:.3g} particle-steps/s, {e/d:.2f} x the default), "
      f"LIGGGHTS closest {l:.2f} s (LIGGGHTS / grainlab eq. 5 = {l/e:.2f})")
open(csv, "a").write(f"{t},{d:.4f},{e:.4f},{l:.4f},{e/d:.4f},{l/e:.4f},{n*steps/e:.4g}\n")
PY
done
