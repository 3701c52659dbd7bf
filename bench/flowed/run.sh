#!/usr/bin/env bash
# Storage-order benchmark: the gain of re-sorting the particle store into spatial order
# (simulation.sort_every, ADR 0003) on 100,000 spheres after they have flowed.
# usage: bench/flowed/run.sh [STEPS]      default 2000
# 1. Flow stage (once; skipped if its end checkpoint exists): bench/flowed/flow.toml, 100,000
#    spheres stirred by three crossed shear flows in a fully periodic box for 100,000 steps, on
#    FLOW_THREADS threads (default 1), with sort_every = 0. Then mixing.py measures how far apart
#    the neighbour pairs of the flowed state started, and their distance in memory (ids).
# 2. From the flow's end checkpoint, STEPS timed steps (THREADS threads, default 2) for each
#    variant of VARIANTS, alternating, REPEAT rounds (default 3). After a restart the store is
#    in id order, which the flow has scrambled in space:
#      none   sort_every = 0: never re-sorted
#      once   sort_every = <restart step>: re-sorted once, at the first neighbour rebuild (the
#             sort counter starts at step 0 after a restart, so the first rebuild is due)
#      every  sort_every = 1: re-sorted at every rebuild
#    Times are loop_time of run.json (inside step() only); the fastest run of each variant
#    counts (the machine is shared, and interference only ever makes a run slower). history.csv
#    must be identical in every run (md5 printed).
# Writes bench/flowed/results.csv (every run) and bench/flowed/results.txt (the summary and the
# mixing figures). Environment: REPEAT, VARIANTS, THREADS, FLOW_THREADS, WAIT_IDLE, GRAINLAB_BIN,
# GRAINLAB_BENCH_DIR, FLOW_SCENARIO, RESULTS_DIR (see bench/README.md#storage-order).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
STEPS=${1:-2000}
REPEAT=${REPEAT:-3}
VARIANTS=${VARIANTS:-"none once every"}
THREADS=${THREADS:-2}
FLOW_THREADS=${FLOW_THREADS:-1}
WAIT_IDLE=${WAIT_IDLE:-1200}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/flowed}
[[ $STEPS =~ ^[1-9][0-9]*$ ]] || { echo "STEPS must be a positive integer, not '$STEPS'"; exit 2; }
[[ $REPEAT =~ ^[1-9][0-9]*$ ]] || { echo "REPEAT must be a positive integer, not '$REPEAT'"; exit 2; }
[[ $WAIT_IDLE =~ ^[0-9]+$ ]] || { echo "WAIT_IDLE must be a number of seconds, not '$WAIT_IDLE'"; exit 2; }
for v in $VARIANTS; do
  case $v in none|once|every) ;; *) echo "unknown variant '$v' (none, once, every)"; exit 2 ;; esac
done
mkdir -p "$WORK"
PY=/usr/bin/python3
SCEN=${FLOW_SCENARIO:-$HERE/flow.toml}
RESULTS=${RESULTS_DIR:-$HERE}

# A private copy of the binary, made once: the flow checkpoint and every timed run use the same
# code, and a rebuild meanwhile changes nothing. Delete WORK/grainlab (and WORK/flow if the
# physics changed) to measure another build.
GL=$WORK/grainlab
if [ ! -x "$GL" ]; then
  SRC_GL=${GRAINLAB_BIN:-$ROOT/build/apps/grainlab}
  [ -x "$SRC_GL" ] || { echo "no grainlab binary at $SRC_GL (run scripts/build.sh or set GRAINLAB_BIN)"; exit 2; }
  cp -p "$SRC_GL" "$GL"
fi

# 1. The flow stage.
FLOW_STEPS=$(awk -F'[ =#]+' '$1 == "steps" {print $2; exit}' "$SCEN")
L=$(sed -n 's/^domain_max = \[\([0-9.e-]*\),.*/\1/p' "$SCEN")
CKPT=$(printf '%s/flow/checkpoints/step_%012d.ckpt' "$WORK" "$FLOW_STEPS")
if [ ! -f "$CKPT" ]; then
  echo "flow stage: $FLOW_STEPS steps on $FLOW_THREADS thread(s), log $WORK/flow.log (35 minutes on one thread of the 2-core VM)"
  "$GL" run "$SCEN" -o "$WORK/flow" -j "$FLOW_THREADS" > "$WORK/flow.log" 2>&1 || { tail -5 "$WORK/flow.log"; exit 1; }
fi
[ -f "$CKPT" ] || { echo "the flow stage left no checkpoint $CKPT"; exit 1; }
tail -1 "$WORK/flow.log" 2>/dev/null | sed 's/^/flow stage: /' || true
if [ ! -s "$WORK/mixing.txt" ]; then
  "$GL" export "$WORK/flow" --frame 0 -o "$WORK/flow_start.csv"
  "$GL" export "$WORK/flow" --frame "$FLOW_STEPS" -o "$WORK/flow_end.csv"
  SKIN=$("$GL" check "$SCEN" | awk '/neighbour skin/ {print $3}')
  $PY "$HERE/mixing.py" "$WORK/flow_start.csv" "$WORK/flow_end.csv" "$L" "$SKIN" > "$WORK/mixing.txt"
fi
echo "mixing (neighbour pairs of the flowed state; after a restart slot order = id order):"
sed 's/^/  /' "$WORK/mixing.txt"

# 2. The timed runs.
# Before each run, wait up to WAIT_IDLE seconds until the CPUs have been >= 90 % idle for 3 s
# (on 2 cores a 2-thread run waits at every barrier for a core that another job holds).
wait_idle() {
  [ "$WAIT_IDLE" -gt 0 ] || return 0
  $PY - "$WAIT_IDLE" <<'PY'
import sys, time
def sample():
    f = list(map(int, open("/proc/stat").readline().split()[1:]))
    return f[3] + f[4], sum(f)
t_start = time.time()
end = t_start + float(sys.argv[1])
while time.time() < end:
    i0, t0 = sample(); time.sleep(3); i1, t1 = sample()
    if (i1 - i0) >= 0.90 * (t1 - t0):
        waited = time.time() - t_start
        if waited > 10:
            print(f"    (waited {waited:.0f} s for the CPUs to be idle)")
        break
else:
    print("    (the machine did not become idle within WAIT_IDLE; running anyway)")
PY
}
busy_jiffies() { awk '/^cpu / {print $2 + $3 + $4 + $7 + $8 + $9}' /proc/stat; }
rm -f "$WORK/runs.jsonl"
END_STEP=$((FLOW_STEPS + STEPS))
echo "timed: $STEPS steps from step $FLOW_STEPS, $THREADS threads, variants: $VARIANTS, $REPEAT rounds"
for round in $(seq "$REPEAT"); do
  for v in $VARIANTS; do
    case $v in none) se=0 ;; once) se=$FLOW_STEPS ;; every) se=1 ;; esac
    out=$WORK/run_$v
    wait_idle
    load1=$(cut -d' ' -f1 /proc/loadavg)
    b0=$(busy_jiffies)
    /usr/bin/time -f '%U %S %e' -o "$WORK/time.txt" \
      "$GL" run --restart "$CKPT" -o "$out" -q -j "$THREADS" \
        --set "simulation.steps=$END_STEP" --set "simulation.sort_every=$se" \
        --set output.history_every=100 --set output.frame_every=0 --set output.contacts=false \
        --set output.checkpoint_every=0 --set output.checkpoints_kept=1
    b1=$(busy_jiffies)
    # CPU share of the other processes during the run: busy time of all CPUs minus this run's.
    others=$($PY -c 'import sys; u, s, e = map(float, open(sys.argv[1]).read().split()[-3:]); b0, b1, hz, n = map(float, sys.argv[2:]); print(max(0.0, ((b1 - b0) / hz - u - s) / (e * n)))' \
      "$WORK/time.txt" "$b0" "$b1" "$(getconf CLK_TCK)" "$(nproc)")
    $PY "$HERE/report.py" add "$WORK" "$round" "$v" "$se" "$out" "$load1" "$others"
    cp "$out/history.csv" "$WORK/history_${v}_$round.csv"
  done
done
COMMENT="$(date -u +%FT%TZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) ($(nproc) cores); $("$GL" --version) (binary md5 $(md5sum "$GL" | cut -c1-12), mtime $(date -u -r "$GL" +%FT%TZ)); $STEPS steps from step $FLOW_STEPS of bench/flowed/flow.toml, $THREADS threads, best of $REPEAT"
status=0
$PY "$HERE/report.py" summary "$WORK" "$STEPS" "$RESULTS/results.csv" "$COMMENT" > "$WORK/summary.txt" || status=$?
cat "$WORK/summary.txt"
{ echo "# $COMMENT"; cat "$WORK/summary.txt"; echo "mixing of the flowed state (bench/flowed/mixing.py):"; sed 's/^/  /' "$WORK/mixing.txt"; } > "$RESULTS/results.txt"
echo "results: $RESULTS/results.csv, $RESULTS/results.txt"
exit $status
