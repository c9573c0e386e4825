#!/bin/bash
# Run one flowsolver job for a pipeline, resuming it where an earlier try was stopped.
#   flow_run.sh FLOWSOLVER OUT_DIR SCENE MEMBRANE_FILE [--set key=value ...]
# Writes OUT_DIR/done when the run has finished. If OUT_DIR holds a checkpoint but no `done`
# (the run was stopped: Ctrl-C, SIGTERM, a killed job) and the checkpoint is newer than the
# scene, the membrane file and the solver, the run continues from it (flowsolver --resume);
# otherwise it starts afresh.
set -euo pipefail
if [[ $# -lt 4 ]]; then
  echo "usage: $0 FLOWSOLVER OUT_DIR SCENE MEMBRANE_FILE [--set key=value ...]" >&2
  exit 2
fi
solver=$1 out=$2 scene=$3 membrane=$4
shift 4
ck=$out/checkpoint.h5
mkdir -p "$out"
if [[ ! -f $out/done && -f $ck && $ck -nt $scene && $ck -nt $membrane && $ck -nt $solver ]]; then
  echo "flow_run: resuming the stopped run in $out from $ck"
  "$solver" --resume "$ck"
else
  rm -f "$out/done"
  "$solver" "$scene" --set cells.membrane_file="$membrane" --set run.output_dir="$out" "$@"
fi
touch "$out/done"
