#!/usr/bin/env bash
# A stopped and resumed run leaves the same files as a run never stopped: every dataset and row
# of flow.h5, cells.h5 and the checkpoint, every line of cells.csv and cell_events.csv, every
# frame (particles_*.vtu, cells_*.vtp) and both .pvd indices (provenance aside:
# tests/cli/compare_outputs.py). Stops: run.max_steps, run.end_time off the output grid, SIGTERM
# at three moments, and kill -9 (resumed from the last periodic checkpoint). Before the fix a stop
# left an extra frame and an extra, off-grid sample row (17 frames against 16, 152 rows against 151).
# Usage: resume_outputs.sh <flowsolver> <shapegen>
set -u
fs=$1 sg=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1  # bit for bit needs the same thread count on both sides
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
cmp_dirs() { /usr/bin/python3 "$(dirname "$0")/compare_outputs.py" "$work/ref" "$1"; }

"$sg" --set mesh.nodes=162 --set output.dir="$work/m" > "$work/sg.log" 2>&1 || { echo "FAIL shapegen"; exit 1; }
# one cell in a sheared channel; outputs every 0.0002 ms, samples every 0.00005 ms
cat > "$work/scene.toml" <<EOT
[geometry]
type = "channel"
[channel]
length = 12.0
height = 10.0
width = 10.0
shear_stress = 2.0
[cells]
layout = "single"
axis = "y"
membrane_file = "$work/m/rbc.h5"
[sph]
dp = 0.5
[run]
end_time = 0.003
output_interval = 0.0002
series_interval = 0.00005
checkpoint_interval = 0.0003
threads = 1
EOT
"$fs" "$work/scene.toml" --set run.output_dir="$work/ref" > "$work/ref.log" 2>&1 || { echo "FAIL reference run: exit $?"; exit 1; }
steps=$(sed -n 's/^done: \([0-9]*\) steps.*/\1/p' "$work/ref.log")

one() {  # NAME: a stopped run in $work/NAME resumed to the end, compared with the reference
  local name=$1 out
  if out=$(cmp_dirs "$work/$name"); then echo "ok   $name: $(echo "$out" | tail -n 1)"
  else fail "$name:"; echo "$out"; fi
}

# run.max_steps: a stop between two outputs
"$fs" "$work/scene.toml" --set run.output_dir="$work/steps" --set run.max_steps=$((steps / 2 + 3)) > /dev/null 2>&1 \
  || fail "max_steps: exit $?"
"$fs" --resume "$work/steps/checkpoint.h5" --set run.max_steps=0 > /dev/null 2>&1 || fail "max_steps resume: exit $?"
one steps
# run.end_time off the output grid, then a longer end time
"$fs" "$work/scene.toml" --set run.output_dir="$work/end" --set run.end_time=0.0011 > /dev/null 2>&1 || fail "end_time: exit $?"
"$fs" --resume "$work/end/checkpoint.h5" --set run.end_time=0.003 > /dev/null 2>&1 || fail "end_time resume: exit $?"
one end
# SIGTERM at three moments (the checkpoint of the stop, exit 130), and kill -9 (the last periodic one)
for s in term:0.6 term:1.2 term:1.9 kill:1.5; do
  sig=${s%%:*} delay=${s#*:} d=$work/$sig$delay
  "$fs" "$work/scene.toml" --set run.output_dir="$d" > "$d.log" 2>&1 &
  pid=$!
  sleep "$delay"
  if [[ $sig == term ]]; then kill -TERM $pid; else kill -9 $pid; fi
  wait $pid 2>/dev/null
  rc=$?
  if [[ -f $d/checkpoint.h5 ]]; then
    "$fs" --resume "$d/checkpoint.h5" > "$d.resume.log" 2>&1 || { fail "$sig at $delay s: resume exit $?"; continue; }
  else
    "$fs" "$work/scene.toml" --set run.output_dir="$d" > "$d.resume.log" 2>&1 || { fail "$sig at $delay s: rerun"; continue; }
  fi
  echo "     $sig at $delay s: exit $rc, $(grep -o 'resumed .* at step [0-9]*' "$d.resume.log" || echo 'finished before the signal or run again')"
  one "$sig$delay"
done
[[ $fails -eq 0 ]] || exit 1
echo "every stopped and resumed run left the files of the uninterrupted one"
