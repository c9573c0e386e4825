#!/bin/bash
# Run one flowsolver job for a pipeline, resuming it where an earlier try was stopped.
#   flow_run.sh FLOWSOLVER OUT_DIR SCENE MEMBRANE_FILE [--set key=value ...]
# Writes OUT_DIR/done when the run has finished. If OUT_DIR holds a checkpoint but no `done`
# (the run was stopped: Ctrl-C, SIGTERM, a killed job, a node failure), flowsolver --continue
# decides by content, not by file times: the run continues from the checkpoint when it was
# made from the same resolved scene (run.* keys aside: a longer run.end_time extends the run)
# and the same membrane file content, whatever the solver binary's age (a rebuild does not
# discard hours; the log names both versions); otherwise it starts afresh and says which key
# or file differs.
# Each try appends "wall_seconds exit_code" to OUT_DIR/wall_seconds, also a try stopped by
# SIGTERM, SIGINT or SIGHUP (a killed job, the end of a session, Ctrl-C): the signal is passed
# to flowsolver, which writes its checkpoint and exits 130, and the line is written before
# this script exits with that code (only SIGKILL loses the try's line). With
# FLOW_RUN_ACCEPT_UNSTABLE=1 a run that went unstable (flowsolver exit 3) counts as finished
# (a sweep records it as an outcome and goes on); its `done` then holds "unstable".
set -euo pipefail
if [[ $# -lt 4 ]]; then
  echo "usage: $0 FLOWSOLVER OUT_DIR SCENE MEMBRANE_FILE [--set key=value ...]" >&2
  exit 2
fi
solver=$1 out=$2 scene=$3 membrane=$4
shift 4
ck=$out/checkpoint.h5
mkdir -p "$out"
start=$(date +%s.%N)
rc=0
cont=()
if [[ ! -f $out/done && -f $ck ]]; then
  echo "flow_run: a stopped run in $out: continuing from $ck if its scene and membrane are these"
  cont=(--continue "$ck")
fi
rm -f "$out/done"
# flowsolver in the background, so that a signal to this script is handled at once (a
# foreground child would defer the trap until it ended) and passed on to it; with
# --pdeathsig it also gets SIGTERM (checkpoint, exit 130) when this script dies by SIGKILL,
# instead of running on beside a relaunch (whose flowsolver its lock on OUT_DIR then refuses)
die_with_us=()
command -v setpriv >/dev/null 2>&1 && die_with_us=(setpriv --pdeathsig TERM --)
"${die_with_us[@]}" "$solver" "$scene" --set cells.membrane_file="$membrane" --set run.output_dir="$out" "$@" "${cont[@]}" &
child=$!
trap 'kill -s TERM "$child" 2>/dev/null || true' TERM INT HUP
while :; do
  rc=0
  wait "$child" || rc=$?
  kill -0 "$child" 2>/dev/null || break  # it has exited (else a trap cut the wait short: wait again)
done
# its own status, should it have exited just after a trap cut the wait short (127: the wait
# above already returned it)
again=0
wait "$child" 2>/dev/null || again=$?
[[ $again -ne 127 ]] && rc=$again
trap - TERM INT HUP
echo "$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') $rc" >> "$out/wall_seconds"
if [[ $rc -eq 3 && ${FLOW_RUN_ACCEPT_UNSTABLE:-0} == 1 ]]; then
  echo "flow_run: the run in $out went unstable; recorded as its outcome"
  echo unstable > "$out/done"
  exit 0
fi
[[ $rc -eq 0 ]] || exit "$rc"
echo finished > "$out/done"
