#!/bin/bash
# Run one pipeline job (a flow_run.sh command line) on the local shell or through Slurm.
#   launch_run.sh RUN_DIR COMMAND [ARG ...]
# The launcher is chosen by $LAUNCHER (default local):
#   local  runs COMMAND here, in the foreground.
#   slurm  submits COMMAND with sbatch (one job per run), records the job id in
#          RUN_DIR/slurm_job, waits for the job to leave the queue, and succeeds when the job
#          left RUN_DIR/done. Invoked again while that job is still pending or running, it
#          waits for the same job instead of submitting a second one; invoked after a job
#          that failed or was cancelled, it submits again (flow_run.sh resumes the run from
#          its checkpoint).
# Slurm resources, from the environment (make passes its variables of the same names):
#   SLURM_PARTITION, SLURM_ACCOUNT  partition / account (unset: the cluster's defaults)
#   SLURM_TIME                      time limit per run (sbatch --time, e.g. 04:00:00)
#   SLURM_MEM                       memory per run (sbatch --mem, e.g. 4G)
#   RUN_THREADS                     OpenMP threads per run = cpus per task (default 2)
#   SLURM_EXTRA                     further sbatch options, split on spaces
#   SLURM_POLL                      seconds between queue polls (default 10)
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 RUN_DIR COMMAND [ARG ...]   (LAUNCHER=local|slurm)" >&2
  exit 2
fi
dir=$1
shift
launcher=${LAUNCHER:-local}
threads=${RUN_THREADS:-2}
if ! [[ $threads =~ ^[1-9][0-9]*$ ]]; then
  echo "launch_run: RUN_THREADS must be a positive integer, got '$threads'" >&2
  exit 2
fi
mkdir -p "$dir"

case $launcher in
  local)
    OMP_NUM_THREADS=$threads exec "$@"
    ;;
  slurm) ;;
  *)
    echo "launch_run: LAUNCHER must be local or slurm, got '$launcher'" >&2
    exit 2
    ;;
esac

for tool in sbatch squeue; do
  command -v "$tool" >/dev/null || { echo "launch_run: LAUNCHER=slurm but '$tool' is not on PATH" >&2; exit 2; }
done
[[ -f $dir/done ]] && exit 0

# the job this run directory already has in the queue, if any
job=""
if [[ -f $dir/slurm_job ]]; then
  old=$(<"$dir/slurm_job")
  if [[ $old =~ ^[0-9]+$ ]] && [[ -n $(squeue -h -j "$old" -o %T 2>/dev/null) ]]; then
    job=$old
    echo "launch_run: $dir: job $job is still queued or running; waiting for it"
  fi
fi

if [[ -z $job ]]; then
  opts=(--parsable --job-name "rbc-$(basename "$(dirname "$dir")")-$(basename "$dir")"
        --output "$dir/slurm-%j.out" --chdir "$dir" --nodes 1 --ntasks 1 --cpus-per-task "$threads"
        --export "ALL,OMP_NUM_THREADS=$threads")
  [[ -n ${SLURM_PARTITION:-} ]] && opts+=(--partition "$SLURM_PARTITION")
  [[ -n ${SLURM_ACCOUNT:-} ]] && opts+=(--account "$SLURM_ACCOUNT")
  [[ -n ${SLURM_TIME:-} ]] && opts+=(--time "$SLURM_TIME")
  [[ -n ${SLURM_MEM:-} ]] && opts+=(--mem "$SLURM_MEM")
  # shellcheck disable=SC2206  # split on purpose
  [[ -n ${SLURM_EXTRA:-} ]] && opts+=($SLURM_EXTRA)
  cmd=$(printf '%q ' "$@")
  out=$(sbatch "${opts[@]}" --wrap "$cmd")
  job=${out%%;*}
  if ! [[ $job =~ ^[0-9]+$ ]]; then
    echo "launch_run: sbatch did not return a job id: '$out'" >&2
    exit 1
  fi
  echo "$job" > "$dir/slurm_job.tmp" && mv "$dir/slurm_job.tmp" "$dir/slurm_job"
  echo "launch_run: $dir: submitted job $job"
fi

poll=${SLURM_POLL:-10}
while [[ -n $(squeue -h -j "$job" -o %T 2>/dev/null) ]]; do sleep "$poll"; done

if [[ -f $dir/done ]]; then
  echo "launch_run: $dir: job $job finished"
  exit 0
fi
state=""
command -v sacct >/dev/null && state=$(sacct -n -X -j "$job" -o State,ExitCode 2>/dev/null | head -1 | xargs || true)
echo "launch_run: $dir: job $job ended without finishing the run (${state:-state unknown}); its log:" >&2
tail -n 20 "$dir/slurm-$job.out" >&2 2>/dev/null || true
echo "launch_run: run make again to resubmit it (it resumes from its checkpoint)" >&2
exit 1
