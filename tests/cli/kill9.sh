#!/usr/bin/env bash
# Issue #13: a run killed with SIGKILL at random moments (several seeds) leaves only complete
# files under their final names, and resuming it (from its last checkpoint, or afresh when it
# died before the first) reaches the same final state, bit for bit, as a run never killed,
# with one time-series sample per time. A run resumed into a new output directory lists the
# earlier VTK files in its .pvd, and its time series goes on without a duplicate or a gap.
# Temporaries of the killed process are removed on resume.
# Usage: kill9.sh <flowsolver>
set -u
fs=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "$0")/check_outputs.sh"
export OMP_NUM_THREADS=1  # bit for bit needs the same thread count on both sides
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
args=(--set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5
      --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.end_time=0.02 --set run.output_interval=0.002
      --set run.checkpoint_interval=0.001)

# the final particle state and the time series of a run directory, as one line of text
state() {
  /usr/bin/python3 - "$1" <<'PY'
import hashlib, sys, h5py, numpy as np
d = sys.argv[1]
with h5py.File(f"{d}/checkpoint.h5", "r") as h:
    p = h["particles"]
    order = np.argsort(p["id"][()])
    parts = [h.attrs["steps"], repr(h.attrs["time_us"])]
    parts += [hashlib.sha1(p[k][()][order].tobytes()).hexdigest()[:12] for k in ("x", "y", "z", "vx", "vy", "vz", "rho")]
with h5py.File(f"{d}/flow.h5", "r") as h:
    t = h["timeseries/time"][()]
if np.any(np.diff(t) <= 0):
    print("time series not strictly increasing:", t)
    sys.exit(1)
print(" ".join(str(x) for x in parts), len(t))
PY
}

# a temporary of a process that no longer runs (pid 999999) is removed; another name is kept
mkdir -p "$work/ref" && touch "$work/ref/flow.h5.tmp-999999" "$work/ref/notes.tmp-abc"
"$fs" "${args[@]}" --set run.output_dir="$work/ref" > "$work/ref.log" 2>&1 || { fail "reference run: exit $?"; exit 1; }
[[ ! -e $work/ref/flow.h5.tmp-999999 && -e $work/ref/notes.tmp-abc ]] || fail "stale temporary handling"
rm -f "$work/ref/notes.tmp-abc"
want=$(state "$work/ref") || { fail "reference state"; exit 1; }

for seed in 1 2 3 4; do
  d=$work/k$seed
  delay=$(awk -v s=$seed 'BEGIN { srand(s); printf "%.2f", 0.3 + 2.0 * rand() }')
  "$fs" "${args[@]}" --set run.output_dir="$d" > "$d.log" 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 $pid 2>/dev/null
  wait $pid 2>/dev/null
  check_files "$d" allow-tmp || fail "seed $seed: files after kill -9 at ${delay} s"
  # the killed process's temporaries (if it died inside a write) are removed on resume
  if [[ -f $d/checkpoint.h5 ]]; then
    "$fs" --resume "$d/checkpoint.h5" > "$d.resume.log" 2>&1 || { fail "seed $seed: resume exit $?"; continue; }
    how="resumed from step $(sed -n 's/.*resumed .* at step \([0-9]*\),.*/\1/p' "$d.resume.log")"
  else
    "$fs" "${args[@]}" --set run.output_dir="$d" > "$d.resume.log" 2>&1 || { fail "seed $seed: rerun exit $?"; continue; }
    how="killed before the first checkpoint, run again"
  fi
  check_files "$d" || fail "seed $seed: files after the resume"
  got=$(state "$d") || { fail "seed $seed: state"; continue; }
  if [[ "$got" == "$want" ]]; then echo "ok   seed $seed: killed at ${delay} s, $how, same final state"
  else fail "seed $seed: killed at ${delay} s, $how: final state differs: $got against $want"; fi
done

# resume into a new output directory: the .pvd lists the first directory's files too
"$fs" "${args[@]}" --set run.end_time=0.006 --set run.output_dir="$work/first" > /dev/null 2>&1 || fail "first part"
"$fs" --resume "$work/first/checkpoint.h5" --set run.end_time=0.012 --set run.output_dir="$work/second" \
  > /dev/null 2>&1 || fail "second part"
check_files "$work/second" || fail "second directory's files (its particles.pvd)"
n=$(grep -c "<DataSet" "$work/second/particles.pvd")
[[ $n -ge 6 ]] || fail "particles.pvd in the new directory lists $n files"
/usr/bin/python3 - "$work/second/flow.h5" <<'PY' || fail "second part: time series"
import sys, h5py, numpy as np
t = h5py.File(sys.argv[1], "r")["timeseries/time"][()]
d = np.diff(t)
# one sample per time, on one grid: no duplicate and no gap at the resume (0.0002 ms apart)
assert np.all(d > 0) and d.max() < 0.0003, (t, d)
print(f"ok   time series across the resume: {t.size} samples, spacing {d.min():.5f} .. {d.max():.5f} ms")
PY
echo "ok   resumed into a new directory: particles.pvd lists $n files, all found"
[[ $fails -eq 0 ]] || exit 1
