#!/usr/bin/env bash
# The crushable-polygon study's cost at its full size: examples/biaxial_crushable_study.toml
# (2,918 polygons, 43,869 discs, the flexible boundary, tau_f^0 = 2.5 MPa). The specimen is
# prepared once (growth, compression, boundary, recompression: scripts/crushable_ensemble.sh
# prepare), sheared WARM steps (past the first splits, which come at once when breakage is
# switched on), then STEPS steps are timed on 1 and on 2 threads. Reports the cost per step,
# by stage, and the projected wall time of shearing to 20 % (the study's platens: 50 mm/s each)
# on 1 and 2 threads, beside the preparation's measured time.
# usage: bench/run_crushable_biaxial.sh            (PREPARED=DIR: a prepared ensemble folder to reuse)
# WARM (default 20000), STEPS (default 4000). Run it on a quiet machine (nothing else running):
# the clump path is memory-bound. Writes bench/results/crushable-biaxial-<host>.csv.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WARM=${WARM:-20000}
STEPS=${STEPS:-4000}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_crushable}
PREPARED=${PREPARED:-$WORK/ens}
mkdir -p "$WORK" "$ROOT/bench/results"
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
SCENARIO=$ROOT/examples/biaxial_crushable_study.toml
OUTCSV=$ROOT/bench/results/crushable-biaxial-$(hostname).csv
if ! ls "$PREPARED"/prepared/checkpoints/step_*.ckpt >/dev/null 2>&1; then
  echo "preparing the study's specimen (about 6 minutes on 1 thread)"
  GRAINLAB=$GL OMP_NUM_THREADS=1 bash "$ROOT/scripts/crushable_ensemble.sh" prepare "$SCENARIO" "$PREPARED" -q
fi
PREP=$(ls "$PREPARED"/prepared/checkpoints/step_*.ckpt | sort | tail -1)
if ! ls "$WORK"/warm/checkpoints/step_*.ckpt >/dev/null 2>&1; then
  echo "shearing $WARM steps (1 thread)"
  rm -rf "$WORK/warm"
  "$GL" run --restart "$PREP" -o "$WORK/warm" -q -j 1 --set biaxial.prepare_only=false --set biaxial.frame_every_strain=0 \
    --set "output.checkpoint_every=$WARM" --stop-after "$WARM" || [ $? -eq 130 ]  # (--stop-after exits 130)
fi
WARMED=$(ls "$WORK"/warm/checkpoints/step_*.ckpt | sort | tail -1)
for t in 1 2; do
  echo "timing $STEPS steps on $t thread(s)"
  rm -rf "$WORK/time_$t"
  "$GL" run --restart "$WARMED" -o "$WORK/time_$t" -q -j $t --set output.checkpoint_every=0 --stop-after "$STEPS" || [ $? -eq 130 ]
done

/usr/bin/python3 - "$WORK" "$OUTCSV" "$STEPS" "$PREPARED" <<'PY'
import json, platform, sys, time
work, out, steps, prepared = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
prep = json.load(open(f"{prepared}/prepared/run.json"))
warm = json.load(open(f"{work}/warm/run.json"))
cfg = warm["configuration"]["biaxial"]
dt = warm["dt"]
# Shearing to the target strain: both platens at platen_speed close the gap H0 by 2 v t.
h0 = None
with open(f"{work}/warm/history.csv") as f:
    head = f.readline().strip().split(",")
    for line in f:
        row = dict(zip(head, line.strip().split(",")))
        if row.get("stage") == "shear" and float(row["axial_strain"]) > 0:
            e, h = float(row["axial_strain"]), float(row["height"])
            h0 = h / (1 - e)
            break
shear_steps = cfg["target_axial_strain"] * h0 / (2 * cfg.get("platen_speed", 0.05) * dt)
rows = []
for t in (1, 2):
    info = json.load(open(f"{work}/time_{t}/run.json"))
    loop = info["loop_time"] / steps
    st = info["stages"]
    parts = {k[:-2]: st[k] / steps for k in st if k.endswith("_s")}
    rows.append((t, loop, st["final_contacts"], parts, loop * shear_steps / 3600))
    print(f"{t} thread(s): {1e3 * loop:.3g} ms/step, {st['final_contacts']} contacts; shearing to "
          f"{cfg['target_axial_strain']:.0%} ({shear_steps:.0f} steps): {loop * shear_steps / 3600:.3g} h; per step "
          + ", ".join(f"{k} {1e3 * v:.3g} ms" for k, v in parts.items()))
prep_steps = prep["steps_done"]
prep_wall = prep.get("wall_time", float("nan"))
print(f"preparation: {prep_steps} steps, {prep_wall:.0f} s (threads: {prep.get('threads')}); by stage:",
      ", ".join(f"{k} {v['steps']} steps {v['wall_time']:.0f} s" for k, v in prep.get("biaxial_stages", {}).items()))
with open(out, "w") as f:
    f.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {platform.machine()}; examples/biaxial_crushable_study.toml, "
            f"{steps} steps timed after {warm['steps_done']} of shearing; dt {dt:.4g} s, {shear_steps:.0f} steps to the target strain\n")
    f.write("threads,ms_per_step,contacts,projected_shear_hours," + ",".join(f"{k}_ms" for k in rows[0][3]) + "\n")
    for t, loop, c, parts, hours in rows:
        f.write(f"{t},{1e3 * loop:.5g},{c},{hours:.4g}," + ",".join(f"{1e3 * v:.4g}" for v in parts.values()) + "\n")
    f.write(f"# preparation: {prep_steps} steps in {prep_wall:.1f} s on {prep.get('threads')} thread(s)\n")
print("wrote", out)
PY
