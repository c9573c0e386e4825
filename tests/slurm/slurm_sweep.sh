#!/usr/bin/env bash
# Issue #11: LAUNCHER=slurm for real. Starts a one-node Slurm cluster (scripts/slurm_local.sh,
# its own state directory and ports), runs a tiny S6 sweep (preset smoke, two diameters at one
# pressure, a 0.006 ms cap) through `make s6-smoke LAUNCHER=slurm`, checks that each run was
# a Slurm job that completed (the cluster's job-completion log holds the ids the launcher
# recorded) and that the summary files exist, then stops the cluster.
# Usage: slurm_sweep.sh <source dir> <build dir>
set -euo pipefail
src=$1 build=$2
if [[ $(id -u) -ne 0 ]]; then
  echo "skipped: slurmd needs root (this test runs as uid $(id -u))"
  exit 77
fi
work=$(mktemp -d)
export RBC_SLURM_DIR=$work/slurm RBC_SLURM_PORT=${RBC_SLURM_PORT:-6917}
trap '"$src/scripts/slurm_local.sh" stop >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
"$src/scripts/slurm_local.sh" start
export SLURM_CONF=$RBC_SLURM_DIR/slurm.conf
make -C "$src/pipelines" s6-smoke BUILD="$build" RESULTS="$work/results" S6_PRESSURES=350 S6_DIAMETERS="8.4 6.8" \
  S6_TMAX=0.002 S6_TOL=10 LAUNCHER=slurm SLURM_POLL=1 RUN_THREADS=1 SLURM_TIME=00:10:00 > "$work/make.log" 2>&1 \
  || { tail -n 40 "$work/make.log"; tail -n 20 "$RBC_SLURM_DIR"/*.log; exit 1; }
study=$work/results/s6-smoke
fails=0
for d in 8.4 6.8; do
  run=$study/p_350/d_$d
  [[ -f $run/done && -f $run/slurm_job ]] || { echo "FAIL d_c $d: no done / slurm_job"; fails=$((fails + 1)); continue; }
  job=$(<"$run/slurm_job")
  if grep -q "JobId=$job .*Name=rbc-p_350-d_$d JobState=COMPLETED" "$RBC_SLURM_DIR/jobs.log" \
     && [[ -s $run/slurm-$job.out ]]; then
    echo "ok   d_c $d: Slurm job $job COMPLETED"
  else
    echo "FAIL d_c $d: job $job not completed in $RBC_SLURM_DIR/jobs.log"; fails=$((fails + 1))
  fi
done
for f in times.csv critical_diameter.csv critical_diameter.md s6_times.png s6_map.png; do
  [[ -s $study/$f ]] || { echo "FAIL: no $f"; fails=$((fails + 1)); }
done
[[ $(grep -c "not passed by T_max" "$study/times.csv") -eq 2 ]] || { echo "FAIL: times.csv"; cat "$study/times.csv"; fails=$((fails + 1)); }
[[ $fails -eq 0 ]] || exit 1
echo "ok: both runs ran as Slurm jobs; summary files written"
