#!/usr/bin/env bash
# Two grainlab binaries on the same problems in the same run (alternating, best of REPEAT):
# the dense 20k-sphere benchmark (1 and 2 threads, STEPS steps), the 2,000-grain level-set
# packing (1 thread, LS_STEPS steps from the loaded packing), and with MORE=1 the rotating
# drum (20k spheres in a mesh, 1 and 2 threads, STEPS / 2 steps) and the main job (the
# built-in triaxial test, 2 threads). For checking that a change does
# not slow the engine down: build the base in a worktree, e.g.
#   git worktree add /tmp/base <commit> && (cd /tmp/base && bash scripts/build.sh)
#   bench/compare_builds.sh /tmp/base/build/apps/grainlab build/apps/grainlab
# usage: bench/compare_builds.sh BASE NEW   (env: STEPS=2000 LS_STEPS=300 REPEAT=5 MORE=0)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
BASE=$(realpath "$1"); NEW=$(realpath "$2")
STEPS=${STEPS:-2000}; LS_STEPS=${LS_STEPS:-300}; REPEAT=${REPEAT:-5}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_compare}
mkdir -p "$WORK"
loop_time() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['loop_time'])" "$1/run.json"; }
best() {  # name, then the run's arguments after the binary
  local name=$1; shift
  local b_best=1e30 n_best=1e30
  for r in $(seq "$REPEAT"); do
    for which in base new; do
      local bin=$BASE; [ $which = new ] && bin=$NEW
      "$bin" run "$@" -o "$WORK/${name}_$which" -q >/dev/null
      local t; t=$(loop_time "$WORK/${name}_$which")
      if [ $which = base ]; then b_best=$(/usr/bin/python3 -c "print(min($t, $b_best))"); else n_best=$(/usr/bin/python3 -c "print(min($t, $n_best))"); fi
    done
  done
  /usr/bin/python3 -c "print(f'{\"$name\":24s} base {$b_best:8.3f} s  new {$n_best:8.3f} s  new/base {$n_best/$b_best:.4f}')"
}
for t in 1 2; do
  best "spheres_20k_${t}thread" "$ROOT/bench/spheres/bench_20k.toml" -j $t --set "simulation.steps=$STEPS" \
    --set "load.0.file=$SHARED/bench/peers/spheres/data/packing_20k.txt" --set "wall.1.point=[0.025, 0, 0]"
done
[ -f "$WORK/ls/dense.toml" ] || /usr/bin/python3 "$ROOT/bench/levelset/yade_pack.py" \
  "$SHARED/bench/peers/lsdem/pack_2000_fine2.txt" "$WORK/ls" --steps 3000 >/dev/null
best "levelset_2000_1thread" "$WORK/ls/dense.toml" -j 1 --set "simulation.steps=$LS_STEPS" \
  --set output.frame_every=0 --set output.checkpoint_every=0
if [ "${MORE:-0}" = 1 ]; then
  DRUM=$SHARED/bench/peers/drum/data
  for t in 1 2; do
    best "drum_20k_${t}thread" "$ROOT/bench/drum/drum_20k.toml" -j $t --set "simulation.steps=$((STEPS / 2))" \
      --set "output.history_every=$((STEPS / 2))" --set "load.0.file=$DRUM/drum_20k.txt" --set "wall.0.file=$DRUM/drum.stl"
  done
  best "main_job_2thread" -j 2
fi
