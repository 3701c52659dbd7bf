#!/usr/bin/env bash
# Analysis benchmark: one increment of a 54,000-grain specimen (bench/analysis/spheres_54k.toml:
# spheres sheared 1 % in a triaxial test, real contacts) through `grainlab analyze` on one and
# two threads: triangulation, best-fit and effective strain, rotations, band fit, Laguerre
# cells, stresses and fabric; against YADE's TesselationWrapper (per-particle strain of the
# same 54,000 spheres, ../shared/bench/peers/triaxial/tw_bench.py) in the same run.
# usage: bench/run_analysis.sh          Writes bench/results/analysis-<host>.csv. YADE=0 skips the peer.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
PEER=$SHARED/bench/peers/triaxial
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_analysis}
RUN_YADE=${YADE:-1}
REPS=${REPS:-3}
mkdir -p "$WORK" "$ROOT/bench/results"
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
OUTCSV=$ROOT/bench/results/analysis-$(hostname).csv

if [ ! -f "$WORK/tri54k/run.json" ] || ! grep -q '"completed"' "$WORK/tri54k/run.json"; then
  echo "grainlab: the 54,000-sphere specimen, compacted and sheared to 2 % (2 threads, ~10 minutes)"
  "$GL" run "$ROOT/bench/analysis/spheres_54k.toml" -o "$WORK/tri54k" -q -j 2
fi
# The first two frames of shearing (0 % and 1 %).
STEPS=$(ls "$WORK/tri54k/frames" | sed -n 's/^particles_0*\([0-9][0-9]*\)\.vtu$/\1/p' | sort -n)
A=$(echo "$STEPS" | sed -n 1p)
B=$(echo "$STEPS" | sed -n 2p)
: > "$WORK/grainlab.log"
for t in 1 2; do
  for r in $(seq "$REPS"); do
    echo "grainlab analyze --frames $A $B, $t thread(s), repetition $r"
    "$GL" analyze "$WORK/tri54k" --frames "$A" "$B" -o "$WORK/analysis_$t" -j $t --figures none 2>&1 |
      sed -n "s/^/threads=$t /p" | grep ' -> .*grains' >> "$WORK/grainlab.log"
  done
done

if [ "$RUN_YADE" = 1 ]; then
  command -v yade >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; }
  # The same spheres (frame A) as YADE's "x y z r" packing.
  /usr/bin/python3 - "$WORK/tri54k/frames/particles_$(printf %012d "$A").vtu" "$WORK/packing_54k.txt" <<'PY'
import sys, vtk
from vtk.util.numpy_support import vtk_to_numpy
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()
g = r.GetOutput(); x = vtk_to_numpy(g.GetPoints().GetData()); rad = vtk_to_numpy(g.GetPointData().GetArray("radius"))
with open(sys.argv[2], "w") as f:
    f.write("# x y z r [m]\n")
    for p, q in zip(x, rad): f.write("%.9g %.9g %.9g %.9g\n" % (p[0], p[1], p[2], q))
PY
  N=$(grep -vc '^#' "$WORK/packing_54k.txt")
  echo "YADE TesselationWrapper on the same $N spheres (one thread)"
  (cd "$WORK" && yade -n -x -j1 "$PEER/tw_bench.py" packing_54k.txt "$N" "$REPS" yade_tw.tsv > yade_tw.log 2>&1)
fi

/usr/bin/python3 - "$WORK" "$OUTCSV" <<'PY'
import os, re, statistics, sys, time, platform
work, out = sys.argv[1], sys.argv[2]
rows = []
stages = ("read", "triangulation", "strain", "band", "cells", "stress", "total")
runs = {}
for line in open(os.path.join(work, "grainlab.log")):
    t = int(re.search(r"threads=(\d+)", line).group(1))
    n = int(re.search(r"(\d+) grains", line).group(1))
    vals = {k: float(re.search(k + r" ([0-9.]+) s", line).group(1)) for k in stages}
    runs.setdefault(t, []).append((n, vals))
stamp = time.strftime("%Y-%m-%d %H:%M")
for t, rs in sorted(runs.items()):
    n = rs[0][0]
    med = {k: statistics.median(v[k] for _, v in rs) for k in stages}
    for k in stages:
        rows.append(("grainlab", t, n, k, med[k]))
    rows.append(("grainlab", t, n, "best-fit strain incl. triangulation", med["triangulation"] + med["strain"]))
yt = os.path.join(work, "yade_tw.tsv")
if os.path.exists(yt):
    acc = {}
    for line in open(yt):
        label, n, dt, _ = line.rstrip("\n").split("\t")
        acc.setdefault(label, []).append(float(dt))
    for label, v in acc.items():
        rows.append(("yade", 1, int(n), label, statistics.median(v)))
    st = sum(statistics.median(acc[k]) for k in ("setState(0)", "setState(1)", "computeDeformations") if k in acc)
    rows.append(("yade", 1, int(n), "per-particle strain (setState x2 + computeDeformations)", st))
new = not os.path.exists(out)
with open(out, "a") as f:
    if new:
        f.write("date,code,threads,grains,stage,seconds\n")
    for code, t, n, k, v in rows:
        f.write(f"{stamp},{code},{t},{n},{k},{v:.4f}\n")
for r in rows:
    print("%-8s %d thread(s) %6d grains  %-55s %.3f s" % r)
PY
