#!/usr/bin/env bash
# LS-DEM dense-packing benchmark: grainlab side by side with YADE's level-set module on the same
# 2,000 superellipsoids (the peer's five shapes, 1,000 surface nodes, grid spacing 1/20 of the
# smallest diameter), the same contact law, time step and walls, on this machine.
# usage: bench/run_levelset.sh [STEPS]      (default 200 grainlab steps; YADE_STEPS=30)
# Each code is timed in its own relaxed state of the peer's packing (the two codes' contact
# models give different overlaps for the same poses): grainlab relaxes RELAX steps (default
# 3000) first and times STEPS more from that checkpoint. Per contact-step costs use the mean
# number of touching contacts (pairs + walls) over the timed steps. Writes
# bench/results/levelset-<host>.csv.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
PEER=$SHARED/bench/peers/lsdem
PACK=${PACK:-pack_2000_fine2.txt}
STEPS=${1:-200}
RELAX=${RELAX:-3000}
YADE_STEPS=${YADE_STEPS:-30}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_levelset}
mkdir -p "$WORK" "$ROOT/bench/results"
command -v yade >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq yade; }
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
OUTCSV=$ROOT/bench/results/levelset-$(hostname).csv

/usr/bin/python3 "$ROOT/bench/levelset/yade_pack.py" "$PEER/$PACK" "$WORK" --steps "$RELAX"
if [ ! -f "$WORK/relax/checkpoints/step_$(printf %012d "$RELAX").ckpt" ]; then
  echo "relaxing the packing in grainlab ($RELAX steps, 2 threads)"
  "$GL" run "$WORK/dense.toml" -o "$WORK/relax" -q -j 2 --set output.checkpoint_every=$RELAX
fi
CKPT=$WORK/relax/checkpoints/step_$(printf %012d "$RELAX").ckpt
for t in 1 2; do
  "$GL" run "$WORK/dense.toml" --restart "$CKPT" -o "$WORK/time_$t" -q -j $t \
    --set simulation.steps=$((RELAX + STEPS)) --set output.history_every=10
done
for t in 1 2; do
  echo "YADE, $t thread(s), $YADE_STEPS steps"
  (cd "$WORK" && MODE=time N=2000 NNODES=1000 STEPS=$YADE_STEPS PACKIN="$PEER/$PACK" \
    yade -j$t -n -x "$PEER/bench_yade_ls.py" > "$WORK/yade_$t.log" 2>&1) || { tail -20 "$WORK/yade_$t.log"; exit 1; }
done

/usr/bin/python3 - "$WORK" "$OUTCSV" "$STEPS" <<'PY'
import csv, json, sys, time, platform
work, out, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
rows = []
for t in (1, 2):
    info = json.load(open(f"{work}/time_{t}/run.json"))
    s = info["stages"]
    with open(f"{work}/time_{t}/history.csv") as f:
        lines = [l for l in f if not l.startswith("#")]
    hist = list(csv.DictReader(lines))
    contacts = sum(float(r["n_contacts"]) for r in hist) / len(hist)
    sec = info["loop_time"] / s["steps"]
    yade = None
    for line in open(f"{work}/yade_{t}.log"):
        if line.startswith("RESULT "):
            yade = json.loads(line[7:])
    g = dict(code="grainlab", threads=t, sec_per_step=sec, contacts=contacts,
             us_per_contact_step=1e6 * sec / contacts, us_per_grain_step=1e6 * sec / info["particles"],
             node_checks_per_contact_step=s["node_checks"] / s["steps"] / contacts,
             pair_share=s["pair_forces_s"] / info["loop_time"])
    y = dict(code="yade", threads=t, sec_per_step=yade["sec_per_step"], contacts=yade["real_contacts"],
             us_per_contact_step=yade["us_per_real_contact_step"], us_per_grain_step=1e6 * yade["sec_per_step"] / yade["N"],
             node_checks_per_contact_step=float("nan"), pair_share=float("nan"))
    rows += [g, y]
    print(f"{t} thread(s): grainlab {sec*1e3:8.2f} ms/step, {contacts:7.0f} contacts, {g['us_per_contact_step']:6.2f} us/contact-step, "
          f"{g['us_per_grain_step']:6.2f} us/grain-step, {g['node_checks_per_contact_step']:6.1f} node checks/contact-step")
    print(f"             YADE     {y['sec_per_step']*1e3:8.2f} ms/step, {y['contacts']:7.0f} contacts, {y['us_per_contact_step']:6.2f} us/contact-step, "
          f"{y['us_per_grain_step']:6.2f} us/grain-step")
    print(f"             YADE/grainlab per contact-step: {y['us_per_contact_step']/g['us_per_contact_step']:.1f}, per step: {y['sec_per_step']/sec:.1f}")
with open(out, "w") as f:
    f.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {platform.processor() or platform.machine()}; grainlab {steps} steps\n")
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
print("wrote", out)
PY
