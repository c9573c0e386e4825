#!/usr/bin/env bash
# bench/ab_flowsolver.py (issue #12's A/B of two binaries on a resumed state): with the same
# binary as A and B it times both, prints the medians and the ratio, and finds the final
# states identical; a missing binary or a file that is not a checkpoint is refused with a
# message naming it and a non-zero exit.
# Usage: ab_flowsolver.sh <flowsolver> <source dir>
set -u
fs=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
"$fs" --set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5 \
  --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.end_time=0.002 --set run.output_interval=0.002 \
  --set run.threads=1 --set run.output_dir="$work/run" > "$work/run.log" 2>&1 || { fail "making the checkpoint: exit $?"; exit 1; }
ab="$src/bench/ab_flowsolver.py"
/usr/bin/python3 "$ab" --a "$fs" --b "$fs" --checkpoint "$work/run/checkpoint.h5" --span-us 0.5 --threads 1 --reps 2 \
  --work "$work/ab" > "$work/ab.log" 2>&1 || fail "same binary: exit $?"
grep -q "rep 2 B: " "$work/ab.log" || fail "no interleaved runs"
grep -q "B / A wall per simulated us: " "$work/ab.log" || fail "no ratio"
grep -q "final states identical, bit for bit" "$work/ab.log" || fail "the same binary's final states differ"
# the comparison can fail: the starting checkpoint and a final state 0.5 us later differ
/usr/bin/python3 -c "import sys; sys.path.insert(0, '$src/bench'); import ab_flowsolver as m; same, first = m.identical('$work/run/checkpoint.h5', '$work/ab/A/checkpoint.h5'); sys.exit(1 if same else 0)" \
  || fail "two different states were reported identical"
# B on its own checkpoint (another setting's run): timed, states not compared; a bad one refused
cp "$work/run/checkpoint.h5" "$work/ck_b.h5"
/usr/bin/python3 "$ab" --a "$fs" --b "$fs" --checkpoint "$work/run/checkpoint.h5" --checkpoint-b "$work/ck_b.h5" \
  --span-us 0.5 --threads 1 --reps 1 --work "$work/ab2" > "$work/ab2.log" 2>&1 || fail "--checkpoint-b: exit $?"
grep -q "B resumed $work/ck_b.h5: final states not compared" "$work/ab2.log" || fail "--checkpoint-b: $(tail -3 "$work/ab2.log")"
/usr/bin/python3 "$ab" --a "$fs" --b "$fs" --checkpoint "$work/run/checkpoint.h5" --checkpoint-b "$work/run.log" > "$work/bad3.log" 2>&1 \
  && fail "a non-checkpoint B was accepted"
grep -q "run.log: not a flowsolver checkpoint" "$work/bad3.log" || fail "bad B checkpoint message: $(cat "$work/bad3.log")"
/usr/bin/python3 "$ab" --a "$work/none" --b "$fs" --checkpoint "$work/run/checkpoint.h5" > "$work/bad1.log" 2>&1 && fail "a missing binary was accepted"
grep -q "$work/none: not an executable" "$work/bad1.log" || fail "missing binary message: $(cat "$work/bad1.log")"
/usr/bin/python3 "$ab" --a "$fs" --b "$fs" --checkpoint "$work/run.log" > "$work/bad2.log" 2>&1 && fail "a non-checkpoint was accepted"
grep -q "run.log: not a flowsolver checkpoint" "$work/bad2.log" || fail "bad checkpoint message: $(cat "$work/bad2.log")"
if [[ $fails -gt 0 ]]; then
  cat "$work/ab.log"
  exit 1
fi
echo "ab_flowsolver: ok"
