#!/usr/bin/env bash
# Two grainlab binaries on short runs of every example (and the built-in default): the md5 of
# each run's history.csv and of all its frames, side by side. A change that must keep results
# bitwise (a refactoring, a new feature the examples do not use) shows "same" on every line.
# With SORTED=1 a third column runs NEW re-sorting its storage every 50 steps
# (simulation.sort_every), which must not change a bit either.
# usage: bench/compare_bits.sh BASE NEW   (threads: 2)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BASE=$(realpath "$1"); NEW=$(realpath "$2")
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_compare_bits}
mkdir -p "$WORK"
cd "$ROOT"
digest() {  # bin out args...
  local bin=$1 out=$2; shift 2
  "$bin" run "$@" -o "$out" -j 2 -q >/dev/null 2>&1 || { echo "run-failed"; return; }
  # (rows and header; the "# units" comment line of older versions is left out)
  echo "$(grep -v '^#' "$out/history.csv" | md5sum | cut -c1-12)/$(cat "$out"/frames/*.vtu | md5sum | cut -c1-12)"
}
while read -r name args; do
  b=$(digest "$BASE" "$WORK/$name.base" $args)
  n=$(digest "$NEW" "$WORK/$name.new" $args)
  if [ "${SORTED:-0}" = 1 ]; then
    s=$(digest "$NEW" "$WORK/$name.sorted" $args --set simulation.sort_every=50)
    printf "%-14s %s  %s  %s  %s\n" "$name" "$b" "$n" "$s" "$([ "$b" = "$n" ] && [ "$n" = "$s" ] && echo same || echo DIFFERENT)"
  else
    printf "%-14s %s  %s  %s\n" "$name" "$b" "$n" "$([ "$b" = "$n" ] && echo same || echo DIFFERENT)"
  fi
done <<'RUNS'
settle examples/settle_box.toml --set simulation.duration=0.05 --set output.frame_every=500
lsgrains examples/level_set_grains.toml --set simulation.duration=0.02 --set output.frame_every=200
tri_spheres examples/triaxial_spheres.toml --set simulation.steps=12000 --set output.frame_every=2000
pfc3d_a examples/triaxial_pfc3d_a.toml --set simulation.steps=3000
pfc3d_b examples/triaxial_pfc3d_b.toml --set simulation.steps=3000
lsdem examples/triaxial_lsdem.toml --set simulation.steps=600
default --set simulation.steps=6000
clump_pour examples/clump_pour.toml --set simulation.duration=0.02 --set output.frame_every=1000
drum examples/rotating_drum.toml --set simulation.duration=0.02 --set output.frame_every=1000
periodic examples/periodic_shear.toml --set simulation.duration=0.01 --set output.frame_every=1000
biaxial_2d examples/biaxial_2d.toml --set simulation.duration=0.02 --set output.frame_every=1000
RUNS
