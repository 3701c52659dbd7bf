#!/usr/bin/env bash
# Rotating-drum benchmark, grainlab side by side with LIGGGHTS on the same settled state, mesh,
# time step and contact law: 20,000 spheres in a closed drum of 8,160 facets (R 30 mm, L 20 mm)
# turning about z with a period of 1 s, gravity -y, Hertz + tangential history for pairs and
# mesh, E 1e8, nu 0.3, e 0.5, mu 0.5, dt 2e-6 s (../shared/bench/peers/drum).
# usage: bench/run_drum.sh [STEPS]      default 2000
# Times are loop times (grainlab: inside step(), from run.json; LIGGGHTS: "Loop time"). Each code
# runs REPEAT times (default 3) alternately per thread count (1, 2) and the fastest run counts:
# the machines are shared and noisy, and interference only ever makes a run slower. Prints every
# run's time, particle-steps/s, the LIGGGHTS/grainlab ratio, grainlab's stage times, rebuilds and
# contacts, the kinetic energies and the 1 -> 2 thread speed-up; then (CHECK=1) one more run of
# each code that counts pair and wall contacts and the rotational energy at the end. Writes
# bench/results/drum-<host>.csv. Environment: REPEAT, CHECK, WAIT_IDLE, LIGGGHTS_PROCESSORS,
# GRAINLAB_BIN, GRAINLAB_SHARED, GRAINLAB_BENCH_DIR (see bench/README.md).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${GRAINLAB_SHARED:-$ROOT/../shared}
PEER=$SHARED/bench/peers/drum
DATA=$PEER/data
STEPS=${1:-2000}
REPEAT=${REPEAT:-3}
CHECK=${CHECK:-1}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_drum}
[[ $STEPS =~ ^[1-9][0-9]*$ ]] || { echo "STEPS must be a positive integer, not '$STEPS'"; exit 2; }
[[ $REPEAT =~ ^[1-9][0-9]*$ ]] || { echo "REPEAT must be a positive integer, not '$REPEAT'"; exit 2; }
[[ ${WAIT_IDLE:-0} =~ ^[0-9]+$ ]] || { echo "WAIT_IDLE must be a number of seconds, not '$WAIT_IDLE'"; exit 2; }
for f in "$DATA/drum_20k.txt" "$DATA/drum_20k.data" "$DATA/drum.stl" "$PEER/in.bench.ligg"; do
  [ -f "$f" ] || { echo "missing peer file $f (set GRAINLAB_SHARED)"; exit 2; }
done
mkdir -p "$WORK" "$ROOT/bench/results"
rm -f "$WORK/rows.jsonl" "$WORK/check.json"

command -v liggghts >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts; }
SRC_GL=${GRAINLAB_BIN:-$ROOT/build/apps/grainlab}
[ -x "$SRC_GL" ] || [ -n "${GRAINLAB_BIN:-}" ] || bash "$ROOT/scripts/build.sh"
GL=$WORK/grainlab
cp -p "$SRC_GL" "$GL"         # a private copy: a rebuild during the benchmark does not change the binary
REPORT=(/usr/bin/python3 "$ROOT/bench/drum/report.py")
SCEN=$ROOT/bench/drum/drum_20k.toml
GLSET=(--set "simulation.steps=$STEPS" --set "output.history_every=$STEPS"
       --set "load.0.file=$DATA/drum_20k.txt" --set "wall.0.file=$DATA/drum.stl")
LGVAR=(-var datafile "$DATA/drum_20k.data" -var stl "$DATA/drum.stl" -var period 1.0 -var nsteps "$STEPS")
# LIGGGHTS_PROCESSORS (e.g. "* 1 1"): a "processors" line added before read_data of a copy of the
# peer's input. The peer's own input lets LIGGGHTS choose its grid; on 2 ranks it cuts the box at
# y = 0 and every sphere (the bed lies in y < 0) lands on one rank. Results of such a run go to
# drum-<host>-processors.csv, so the default results file always holds the peer's input as is.
LGIN=$PEER/in.bench.ligg
LGNOTE="as in the peer"
OUTCSV=$ROOT/bench/results/drum-$(hostname).csv
if [ -n "${LIGGGHTS_PROCESSORS:-}" ]; then
  LGIN=$WORK/in.bench.processors.ligg
  sed -e "s|^read_data|processors      $LIGGGHTS_PROCESSORS\nread_data|" "$PEER/in.bench.ligg" > "$LGIN"
  grep -q "^processors" "$LGIN" || { echo "could not add the processors line"; exit 1; }
  OUTCSV=$ROOT/bench/results/drum-$(hostname)-processors.csv
  LGNOTE="with processors $LIGGGHTS_PROCESSORS"
fi
COMMENT="$(date -u +%FT%TZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) ($(nproc) cores); $(g++ --version | head -1); $("$GL" --version) (binary md5 $(md5sum "$GL" | cut -c1-12), built $(date -u -r "$SRC_GL" +%FT%TZ), HEAD $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo ?)); LIGGGHTS $(dpkg-query -W -f='${Version}' liggghts 2>/dev/null || echo '?'); steps=$STEPS repeat=$REPEAT; LIGGGHTS input $LGNOTE"
echo "# $COMMENT"
"${REPORT[@]}" start "$DATA/drum_20k.txt" "$DATA/drum_20k.data"

faster() { /usr/bin/python3 -c "import sys; sys.exit(0 if $1 < $2 else 1)"; }
# WAIT_IDLE=S: before each timed run, wait up to S seconds until the CPUs have been >= 95 % idle
# for 2 s (a shared machine: another job's burst makes a 2-thread run several times slower).
wait_idle() {
  [ "${WAIT_IDLE:-0}" -gt 0 ] || return 0
  /usr/bin/python3 - "$WAIT_IDLE" <<'PY'
import sys, time
def sample():
    f = list(map(int, open("/proc/stat").readline().split()[1:]))
    return f[3] + f[4], sum(f)
end = time.time() + float(sys.argv[1])
while time.time() < end:
    i0, t0 = sample(); time.sleep(2); i1, t1 = sample()
    if (i1 - i0) >= 0.95 * (t1 - t0):
        break
else:
    print("    (the machine did not become idle within WAIT_IDLE; running anyway)")
PY
}
for t in 1 2; do
  out=$WORK/out_$t
  best_gl=1e30; best_lg=1e30; gl_runs=(); lg_runs=()
  for rep in $(seq "$REPEAT"); do
    wait_idle
    "$GL" run "$SCEN" -o "$out" -q -j $t "${GLSET[@]}"
    g=$(/usr/bin/python3 -c "import json; print(json.load(open('$out/run.json'))['loop_time'])")
    wait_idle
    (cd "$WORK" && mpirun --allow-run-as-root -np $t liggghts -in "$LGIN" "${LGVAR[@]}" \
      > "$WORK/liggghts_run.log" 2>&1) || { tail -20 "$WORK/liggghts_run.log"; exit 1; }
    l=$(grep -m1 "Loop time" "$WORK/liggghts_run.log" | awk '{print $4}')
    printf '    %s thread(s), run %s: grainlab %.2f s, LIGGGHTS %.2f s  (load average %s)\n' \
      $t "$rep" "$g" "$l" "$(cut -d' ' -f1 /proc/loadavg)"
    gl_runs+=("$g"); lg_runs+=("$l")
    if faster "$g" "$best_gl"; then best_gl=$g; cp "$out/run.json" "$out/best_run.json"; cp "$out/history.csv" "$out/best_history.csv"; fi
    if faster "$l" "$best_lg"; then best_lg=$l; cp "$WORK/liggghts_run.log" "$WORK/liggghts_$t.log"; fi
  done
  /usr/bin/python3 -c "import json, sys; json.dump({'grainlab': [float(x) for x in sys.argv[1].split()], 'liggghts': [float(x) for x in sys.argv[2].split()]}, open(sys.argv[3], 'w'))" \
    "${gl_runs[*]}" "${lg_runs[*]}" "$WORK/times_$t.json"
  "${REPORT[@]}" row "$WORK" $t "$STEPS"
done
"${REPORT[@]}" speedup "$WORK"

if [ "$CHECK" = 1 ]; then
  # Separate runs, so that the timed ones write nothing extra. grainlab: contact frames at 0 and
  # STEPS (pairs and wall contacts are told apart by their wall_contact flag). LIGGGHTS: the
  # peer's input plus the rotational energy and the touching pair contacts in the thermo line,
  # and a local dump of the wall contacts at 0 and STEPS.
  "$GL" run "$SCEN" -o "$WORK/check_grainlab" -q -j 2 "${GLSET[@]}" --set "output.frame_every=$STEPS" --set output.contacts=true
  sed -e 's|^thermo_style.*|compute erot all erotate/sphere\ncompute cn all contact/atom\ncompute ncn all reduce sum c_cn\ncompute wl all wall/gran/local id\ndump dw all local ${nsteps} check_wall_contacts_*.dump c_wl[1]\nthermo_style    custom step atoms ke c_erot c_ncn cpu|' \
    "$LGIN" > "$WORK/check.ligg"
  grep -q "c_erot" "$WORK/check.ligg" || { echo "could not add the check computes to $PEER/in.bench.ligg"; exit 1; }
  (cd "$WORK" && mpirun --allow-run-as-root -np 1 liggghts -in "$WORK/check.ligg" "${LGVAR[@]}" \
    > "$WORK/check_liggghts.log" 2>&1) || { tail -20 "$WORK/check_liggghts.log"; exit 1; }
  "${REPORT[@]}" check "$WORK" "$STEPS"
fi
"${REPORT[@]}" csv "$WORK" "$OUTCSV" "$COMMENT"
echo "results: $OUTCSV"
