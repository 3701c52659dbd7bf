#!/usr/bin/env bash
# The LS-DEM triaxial study's cost at its full size: examples/triaxial_lsdem_study.toml (the
# study's law, platen, membrane; sand grains of Hostun's D50) with 53,939 grains in the study's
# 10 mm x 20 mm specimen, grown in place (start = "grown") for PREP steps, then STEPS steps
# timed from that checkpoint on 1 and on 2 threads. Reports the cost per grain-step and the
# projected cost of the full study (preparation + 15 % axial strain at the example's time step
# and strain rate) in core-hours, beside the study's 480 cores x 17 h = 8,160 core-hours.
# usage: bench/run_lsdem_study.sh [GRAINS]      (default 53939; the mould radius scales with
#                                               GRAINS^(1/3), height 2 x diameter)
# PREP (default 32000 steps: growth, relaxation and compaction to 100 kPa, a dense specimen as
# sheared; the 20,000-grain example reaches it at ~30,000 steps), STEPS (default 200). The
# preparation takes about an hour on 2 cores. Writes bench/results/lsdem-study-<host>.csv.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
GRAINS=${1:-53939}
PREP=${PREP:-32000}
STEPS=${STEPS:-200}
WORK=${GRAINLAB_BENCH_DIR:-/tmp/grainlab_bench_lsdem_study}
mkdir -p "$WORK" "$ROOT/bench/results"
[ -x "$ROOT/build/apps/grainlab" ] || bash "$ROOT/scripts/build.sh"
GL=$ROOT/build/apps/grainlab
SCENARIO=$ROOT/examples/triaxial_lsdem_study.toml
OUTCSV=$ROOT/bench/results/lsdem-study-$(hostname).csv
# The study's specimen for 53,939 grains: radius 5 mm; the top platen and mould above its height.
read -r R TOP LEN < <(/usr/bin/python3 -c "r = 0.005 * ($GRAINS / 53939) ** (1 / 3); print(r, 5 * r, 6 * r)")
SETS=(--set "generate.0.count=$GRAINS" --set "generate.0.cylinder_radius=$R" --set "wall.mould.radius=$R"
      --set "wall.mould.length=$LEN" --set "wall.top.point=[0, 0, $TOP]")
CKPT=$WORK/prep/checkpoints/step_$(printf %012d "$PREP").ckpt
if [ ! -f "$CKPT" ]; then
  echo "growing $GRAINS grains ($PREP steps, 2 threads)"
  rm -rf "$WORK/prep"
  "$GL" run "$SCENARIO" -o "$WORK/prep" -q -j 2 "${SETS[@]}" --set "output.checkpoint_every=$PREP" --stop-after "$PREP" \
    || [ $? -eq 130 ]  # --stop-after stops as if interrupted: exit 130
fi
for t in 1 2; do
  echo "timing $STEPS steps on $t thread(s)"
  rm -rf "$WORK/time_$t"
  "$GL" run --restart "$CKPT" -o "$WORK/time_$t" -q -j $t --stop-after "$STEPS" || [ $? -eq 130 ]
done

/usr/bin/python3 - "$WORK" "$OUTCSV" "$GRAINS" "$STEPS" "$SCENARIO" <<'PY'
import json, platform, sys, time, tomllib
work, out, grains, steps, scenario = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
with open(scenario, "rb") as f:
    sc = tomllib.load(f)
dt, rate = sc["simulation"]["dt"], sc["triaxial"]["axial_strain_rate"]
prep = json.load(open(f"{work}/prep/run.json"))
stages = prep.get("triaxial_stages", {})
prep_steps = sum(s["steps"] for s in stages.values())
shear_steps = 0.15 / (rate * dt)
rows = []
for t in (1, 2):
    info = json.load(open(f"{work}/time_{t}/run.json"))
    loop = info["loop_time"]
    contacts = info["stages"]["final_contacts"]
    us = loop / steps / grains * 1e6
    # The full study: its preparation as measured here, per grain-step at the timed cost, and
    # 15 % of shearing at the example's dt and strain rate.
    hours = us * 1e-6 * grains * (prep_steps + shear_steps) / 3600
    rows.append((t, loop / steps, contacts, us, hours * t))
    print(f"{t} thread(s): {loop / steps:.4g} s/step, {contacts} contacts, {us:.4g} us per grain-step; "
          f"full study ({prep_steps} + {shear_steps:.0f} steps): {hours:.3g} h wall, {hours * t:.4g} core-hours "
          f"(the study: 8,160)")
for name, s in stages.items():
    print(f"  preparation stage {name}: {s['steps']} steps, {s['wall_time']:.0f} s")
with open(out, "w") as f:
    f.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {platform.machine()}; {grains} grains, "
            f"{steps} steps timed after {prep_steps} of preparation; dt {dt}, strain rate {rate}/s\n")
    f.write("threads,sec_per_step,contacts,us_per_grain_step,projected_core_hours,study_core_hours\n")
    for t, sps, c, us, ch in rows:
        f.write(f"{t},{sps:.6g},{c},{us:.6g},{ch:.6g},8160\n")
    for name, s in stages.items():
        f.write(f"# preparation {name}: {s['steps']} steps, {s['wall_time']:.1f} s on 2 threads\n")
print("wrote", out)
PY
