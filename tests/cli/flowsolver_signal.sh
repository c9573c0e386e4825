#!/usr/bin/env bash
# SIGINT / SIGTERM: flowsolver writes a checkpoint, exits 130, and --resume continues from it.
# Usage: flowsolver_signal.sh <path to flowsolver>
set -u
fs=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5
      --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.end_time=100 --set run.checkpoint_interval=0)
fails=0
for sig in INT TERM; do
  timeout --preserve-status --signal=$sig 4 "$fs" "${args[@]}" --set run.output_dir="$work/$sig" >"$work/$sig.log" 2>&1
  rc=$?
  if [[ $rc -ne 130 ]]; then echo "FAIL SIG$sig: exit $rc, want 130"; fails=$((fails + 1)); continue; fi
  grep -q "interrupted by SIG$sig" "$work/$sig.log" || { echo "FAIL SIG$sig: no message"; fails=$((fails + 1)); }
  [[ -f "$work/$sig/checkpoint.h5" ]] || { echo "FAIL SIG$sig: no checkpoint"; fails=$((fails + 1)); continue; }
  step=$(sed -n 's/.*interrupted by SIG[A-Z]* at step \([0-9]*\).*/\1/p' "$work/$sig.log")
  out=$("$fs" --resume "$work/$sig/checkpoint.h5" --set run.max_steps=10 2>&1)
  rc=$?
  if [[ $rc -ne 0 || "$out" != *"resumed"*"at step $step,"* ]]; then
    echo "FAIL SIG$sig: resume rc=$rc: $out"; fails=$((fails + 1)); continue
  fi
  echo "ok   SIG$sig: checkpoint at step $step, resumed"
done
[[ $fails -eq 0 ]] || exit 1
