#!/usr/bin/env bash
# Ensembles of the crushable biaxial test (docs/studies/crushable-biaxial.md, docs/protocols.md):
# one specimen prepared once, then one member per (strength, seed) restarting from it, run by an
# existing scheduler (GNU parallel on one machine, a Slurm job array on a cluster), gathered in
# one table. grainlab writes no scheduler of its own.
#
#   crushable_ensemble.sh prepare SCENARIO DIR [--set K=V ...]
#       runs SCENARIO with biaxial.prepare_only = true into DIR/prepared: growth, compression,
#       the flexible boundary, recompression; its last checkpoint is the prepared specimen. Run it
#       again after an interruption: it goes on from its last checkpoint.
#   crushable_ensemble.sh jobs DIR [--strengths "2.0e6 2.5e6 3.0e6"] [--seeds "1 2 ... 10"] [--unbreakable] [--set K=V ...]
#       writes DIR/jobs.txt, one grainlab command per member (DIR/runs/<name>), each restarting
#       from the prepared specimen with breakage.strength and breakage.seed set (and, with
#       --unbreakable, one member with breakage.enabled = false).
#   crushable_ensemble.sh member DIR NAME [--set K=V ...]
#       runs one member (what each line of jobs.txt calls): from its own last checkpoint if it has
#       one (an interrupted member goes on), else from the prepared specimen; nothing if its
#       run.json says it completed.
#   crushable_ensemble.sh run DIR [-j N]
#       runs the jobs with GNU parallel, N at a time (default: 1; each member uses
#       OMP_NUM_THREADS threads, default 1), logging to DIR/parallel.log; run it again after an
#       interruption: completed members return at once, the others go on.
#   crushable_ensemble.sh slurm DIR [--time HH:MM:SS] [--cpus N]
#       writes DIR/ensemble.slurm, a job array of one task per line of DIR/jobs.txt; submit it
#       with `sbatch DIR/ensemble.slurm`.
#   crushable_ensemble.sh gather DIR
#       DIR/ensemble.csv (a row per member) and DIR/ensemble_summary.csv (mean and standard
#       deviation per strength), by scripts/gather_ensemble.py.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
GRAINLAB="${GRAINLAB:-$here/../build/apps/grainlab}"
PY=/usr/bin/python3

die() { echo "crushable_ensemble: $*" >&2; exit 2; }
[ $# -ge 2 ] || die "usage: crushable_ensemble.sh prepare|jobs|run|slurm|gather ... (see the header of $0)"
cmd="$1"; shift

latest_checkpoint() {
  local d="$1/checkpoints"
  [ -d "$d" ] || die "no checkpoints in $1 (run prepare first)"
  ls "$d"/step_*.ckpt 2>/dev/null | sort | tail -1
}

case "$cmd" in
  prepare)
    [ $# -ge 2 ] || die "usage: prepare SCENARIO DIR [--set K=V ...]"
    scenario="$1"; dir="$2"; shift 2
    mkdir -p "$dir"
    # (an interrupted preparation goes on from its last checkpoint; a finished one is kept)
    if [ -f "$dir/prepared/run.json" ] && grep -q '"status": *"completed"' "$dir/prepared/run.json"; then
      echo "prepared already"
    elif ls "$dir"/prepared/checkpoints/step_*.ckpt >/dev/null 2>&1; then
      "$GRAINLAB" run --restart "$(latest_checkpoint "$dir/prepared")" -o "$dir/prepared" "$@"
    else
      "$GRAINLAB" run "$scenario" -o "$dir/prepared" --set biaxial.prepare_only=true "$@"
    fi
    # (a run that reached its duration before shearing began has no prepared specimen)
    stage="$(tail -1 "$dir/prepared/history.csv" | awk -F, -v col="$(head -1 "$dir/prepared/history.csv" | tr ',' '\n' | grep -n '^stage$' | cut -d: -f1)" '{print $col}')"
    [ "$stage" = "shear" ] || die "the preparation ended in stage '$stage', not where shearing begins: raise simulation.duration and run prepare again"
    ckpt="$(latest_checkpoint "$dir/prepared")"
    echo "prepared specimen: $ckpt"
    ;;
  jobs)
    dir="$1"; shift
    strengths="2.0e6 2.5e6 3.0e6"; seeds="1 2 3 4 5 6 7 8 9 10"; unbreakable=0; sets=()
    while [ $# -gt 0 ]; do
      case "$1" in
        --strengths) strengths="$2"; shift 2 ;;
        --seeds) seeds="$2"; shift 2 ;;
        --unbreakable) unbreakable=1; shift ;;
        --set) sets+=(--set "$2"); shift 2 ;;
        *) die "jobs: unknown option $1" ;;
      esac
    done
    latest_checkpoint "$dir/prepared" > /dev/null  # (prepared?)
    mkdir -p "$dir/runs"
    : > "$dir/jobs.txt"
    absdir="$(cd "$dir" && pwd)"
    # One shell-quoted command per line (paths and values may hold spaces).
    line() { printf 'GRAINLAB=%q ' "$GRAINLAB"; printf '%q ' "$here/crushable_ensemble.sh" member "$absdir" "$@"; echo; }
    # (seeds outer: an ensemble stopped part-way has every strength at the same seeds)
    for seed in $seeds; do
      for s in $strengths; do
        line "tau${s}_seed${seed}" --set "breakage.strength=$s" --set "breakage.seed=$seed" "${sets[@]}" >> "$dir/jobs.txt"
      done
    done
    if [ "$unbreakable" = 1 ]; then line unbreakable --set breakage.enabled=false "${sets[@]}" >> "$dir/jobs.txt"; fi
    echo "$(wc -l < "$dir/jobs.txt") members in $dir/jobs.txt"
    ;;
  member)
    [ $# -ge 2 ] || die "usage: member DIR NAME [--set K=V ...]"
    dir="$1"; name="$2"; shift 2
    out="$dir/runs/$name"
    if [ -f "$out/run.json" ] && grep -q '"status": *"completed"' "$out/run.json"; then
      echo "$name: completed already"; exit 0
    fi
    if [ -d "$out/checkpoints" ] && ls "$out"/checkpoints/step_*.ckpt >/dev/null 2>&1; then
      from="$(latest_checkpoint "$out")"   # (its scenario has the member's keys already)
      exec "$GRAINLAB" run --restart "$from" -o "$out" -q "$@"
    fi
    from="$(latest_checkpoint "$dir/prepared")"
    exec "$GRAINLAB" run --restart "$from" -o "$out" -q --set biaxial.prepare_only=false "$@"
    ;;
  run)
    dir="$1"; shift
    jobs=1
    [ "${1:-}" = "-j" ] && { jobs="$2"; shift 2; }
    command -v parallel >/dev/null || die "GNU parallel is not installed (Debian: apt-get install parallel; scripts/setup.sh installs it)"
    [ -f "$dir/jobs.txt" ] || die "no $dir/jobs.txt (run jobs first)"
    # Every member each time: a completed one returns at once, an interrupted one goes on from
    # its own checkpoint (so no --resume, which would skip the interrupted ones too).
    OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" parallel --will-cite -j "$jobs" --joblog "$dir/parallel.log" < "$dir/jobs.txt"
    ;;
  slurm)
    dir="$1"; shift
    time="24:00:00"; cpus=2
    while [ $# -gt 0 ]; do
      case "$1" in
        --time) time="$2"; shift 2 ;;
        --cpus) cpus="$2"; shift 2 ;;
        *) die "slurm: unknown option $1" ;;
      esac
    done
    [ -f "$dir/jobs.txt" ] || die "no $dir/jobs.txt (run jobs first)"
    n="$(wc -l < "$dir/jobs.txt")"
    abs="$(cd "$dir" && pwd)"
    cat > "$dir/ensemble.slurm" <<EOF
#!/usr/bin/env bash
# One task per member of $abs/jobs.txt (written by crushable_ensemble.sh slurm).
#SBATCH --job-name=crushable-ensemble
#SBATCH --array=1-$n
#SBATCH --cpus-per-task=$cpus
#SBATCH --time=$time
#SBATCH --output=slurm_%A_%a.log
#SBATCH --chdir=$abs
export OMP_NUM_THREADS=\${SLURM_CPUS_PER_TASK:-$cpus}
line="\$(sed -n "\${SLURM_ARRAY_TASK_ID}p" "$abs/jobs.txt")"
echo "task \${SLURM_ARRAY_TASK_ID}: \$line"
eval "\$line"
EOF
    echo "wrote $dir/ensemble.slurm ($n tasks); submit: sbatch $dir/ensemble.slurm"
    ;;
  gather)
    dir="$1"
    "$PY" "$here/gather_ensemble.py" "$dir"
    ;;
  *) die "unknown command $cmd (prepare, jobs, run, slurm, gather)" ;;
esac
