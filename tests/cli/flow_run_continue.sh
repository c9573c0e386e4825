#!/usr/bin/env bash
# A pipeline's stopped run (scripts/flow_run.sh, flowsolver --continue) continues when its inputs
# are the same by content, whatever the files' ages: a solver binary newer than the checkpoint
# (a rebuild) and a membrane file rewritten with the same cells (shapegen rerun) continue it, and a
# longer run.end_time extends it to the state of an uninterrupted run, bit for bit. A changed
# scene key or a membrane file of other content starts afresh, naming the key or the file.
# A try stopped by SIGTERM records its wall time and exit code 130.
# Usage: flow_run_continue.sh <flowsolver> <shapegen> <source dir>
set -u
fs=$1 sg=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1  # bit for bit needs the same thread count on both sides
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
flow_run=$src/scripts/flow_run.sh

"$sg" --set mesh.nodes=600 --set output.dir="$work/m" > "$work/sg.log" 2>&1 || { echo "FAIL shapegen: exit $?"; exit 1; }
"$sg" --set mesh.nodes=600 --set membrane.reduced_volume=0.62 --set output.dir="$work/m2" > "$work/sg2.log" 2>&1 \
  || { echo "FAIL shapegen 2: exit $?"; exit 1; }
# one resting cell in a small shear channel, a few steps (checkpoint at the end of every try)
cat > "$work/scene.toml" <<'EOF'
[geometry]
type = "channel"
[channel]
length = 12.0
height = 10.0
width = 10.0
[cells]
layout = "single"
axis = "y"
[sph]
dp = 0.5
[run]
end_time = 0.0004
output_interval = 0.0002
checkpoint_interval = 0.0002
vtk = false
EOF
# the final particle state of a run directory, as one line of text
state() {
  /usr/bin/python3 - "$1" <<'PY'
import hashlib, sys, h5py, numpy as np
with h5py.File(f"{sys.argv[1]}/checkpoint.h5", "r") as h:
    p = h["particles"]
    order = np.argsort(p["id"][()])
    parts = [h.attrs["steps"], repr(h.attrs["time_us"])]
    parts += [hashlib.sha1(p[k][()][order].tobytes()).hexdigest()[:12] for k in ("x", "y", "z", "vx", "vy", "vz", "rho")]
print(" ".join(str(x) for x in parts))
PY
}

# reference: one uninterrupted run to 0.0008 ms
"$flow_run" "$fs" "$work/ref" "$work/scene.toml" "$work/m/rbc.h5" --set run.end_time=0.0008 > "$work/ref.log" 2>&1 \
  || { fail "reference run: exit $?"; cat "$work/ref.log"; exit 1; }
want=$(state "$work/ref")

# a run to 0.0004 ms that "was stopped" (its done stamp removed), then the solver made newer
# than its checkpoint and shapegen rerun with the same settings (a new file, its creation time
# and so its bytes differ, the cells the same), then asked for 0.0008 ms: it continues
d=$work/run
"$flow_run" "$fs" "$d" "$work/scene.toml" "$work/m/rbc.h5" > "$d.1.log" 2>&1 || fail "first part: exit $?"
rm -f "$d/done"
cp "$work/m/rbc.h5" "$work/rbc.before.h5"
sleep 1 && cp "$fs" "$work/flowsolver" && touch "$work/flowsolver"  # newer than the checkpoint
# (shapegen itself keeps a file whose cells are unchanged: the rerun writes into another folder and
# its file, of other bytes, is copied over the run's)
"$sg" --set mesh.nodes=600 --set output.dir="$work/m3" > "$work/sg3.log" 2>&1 || fail "shapegen rerun: exit $?"
cp "$work/m3/rbc.h5" "$work/m/rbc.h5"
cmp -s "$work/m/rbc.h5" "$work/rbc.before.h5" && fail "the rerun shapegen wrote the same bytes (the case is not exercised)"
"$flow_run" "$work/flowsolver" "$d" "$work/scene.toml" "$work/m/rbc.h5" --set run.end_time=0.0008 > "$d.2.log" 2>&1 \
  || fail "second part: exit $?"
if grep -q "resumed .* at step" "$d.2.log" && ! grep -q "starting afresh" "$d.2.log"; then
  got=$(state "$d")
  [[ $got == "$want" ]] && echo "ok   continued past a newer binary and membrane file: same state as the uninterrupted run ($got)" \
    || fail "continued state differs: got '$got', want '$want'"
else
  fail "the second part did not continue:"; cat "$d.2.log"
fi
[[ $(cat "$d/done") == finished ]] || fail "no done stamp after the second part"

# a changed scene key: afresh, naming the key
rm -f "$d/done"
"$flow_run" "$fs" "$d" "$work/scene.toml" "$work/m/rbc.h5" --set run.end_time=0.0008 --set fluid.plasma_viscosity=0.0015 \
  > "$d.3.log" 2>&1 || fail "changed key: exit $?"
grep -q "starting afresh: the scene differs .* fluid.plasma_viscosity = 0.0015 (other: 0.001)" "$d.3.log" \
  && ! grep -q "resumed" "$d.3.log" && echo "ok   a changed key starts afresh: $(grep -o 'starting afresh.*' "$d.3.log")" \
  || { fail "changed key:"; head -n 5 "$d.3.log"; }

# a membrane file of other content under the same name: afresh, naming the file
rm -f "$d/done"
cp "$work/m2/rbc.h5" "$work/m/rbc.h5"
"$flow_run" "$fs" "$d" "$work/scene.toml" "$work/m/rbc.h5" --set run.end_time=0.0008 --set fluid.plasma_viscosity=0.0015 \
  > "$d.4.log" 2>&1 || fail "changed membrane: exit $?"
grep -q "starting afresh: the membrane file $work/m/rbc.h5 holds other cells" "$d.4.log" && ! grep -q "resumed" "$d.4.log" \
  && echo "ok   a membrane file of other content starts afresh" || { fail "changed membrane:"; head -n 5 "$d.4.log"; }

# a try stopped by SIGTERM to its process group (a killed job, the end of a session) still
# records its wall time, with flowsolver's exit 130, and the next try continues from its
# checkpoint and records its own (plasma only: a channel without cells, long enough to stop)
cat > "$work/long.toml" <<'EOF2'
[geometry]
type = "channel"
[channel]
length = 6.0
height = 5.0
width = 5.0
plate_velocity = 0.01
[sph]
dp = 0.5
[run]
end_time = 5.0
output_interval = 0.002
checkpoint_interval = 0.001
vtk = false
EOF2
l=$work/long
setsid "$flow_run" "$fs" "$l" "$work/long.toml" "$work/m/rbc.h5" > "$l.1.log" 2>&1 &
pg=$!
for _ in $(seq 1 100); do [[ -f $l/checkpoint.h5 ]] && break; sleep 0.1; done
sleep 0.5
kill -TERM -- "-$pg"
wait "$pg"
rc=$?
[[ $rc -eq 130 && $(wc -l < "$l/wall_seconds") -eq 1 && $(awk '{print $2}' "$l/wall_seconds") == 130 && ! -e $l/done ]] \
  && echo "ok   SIGTERM to the group: exit 130, its wall time recorded ($(cat "$l/wall_seconds"))" \
  || { fail "SIGTERM to the group: exit $rc, wall_seconds '$(cat "$l/wall_seconds" 2>/dev/null)'"; tail -n 3 "$l.1.log"; }
t_ms=$(/usr/bin/python3 -c "import h5py, sys; print(h5py.File(sys.argv[1], 'r').attrs['time_us'] / 1000 + 0.002)" "$l/checkpoint.h5")
"$flow_run" "$fs" "$l" "$work/long.toml" "$work/m/rbc.h5" --set run.end_time="$t_ms" > "$l.2.log" 2>&1 || fail "after SIGTERM: exit $?"
grep -q "resumed .* at step" "$l.2.log" && [[ $(wc -l < "$l/wall_seconds") -eq 2 && $(cat "$l/done") == finished ]] \
  && echo "ok   the stopped try continued and recorded its own wall time" \
  || { fail "after SIGTERM: not continued or not recorded"; cat "$l/wall_seconds"; tail -n 3 "$l.2.log"; }

# --continue without a checkpoint starts afresh; with --resume, or without a scene, it is bad input
"$fs" "$work/scene.toml" --set cells.membrane_file="$work/m/rbc.h5" --set run.output_dir="$work/new" \
  --continue "$work/new/checkpoint.h5" > "$work/new.log" 2>&1 || fail "no checkpoint: exit $?"
grep -q "starting afresh: there is no checkpoint" "$work/new.log" && echo "ok   no checkpoint: afresh" || fail "no checkpoint: message"
"$fs" --continue "$d/checkpoint.h5" > "$work/bad.log" 2>&1
rc=$?
[[ $rc -eq 2 ]] && grep -q "continue needs a scene file" "$work/bad.log" && echo "ok   --continue without a scene: exit 2" \
  || fail "--continue without a scene: exit $rc"
# a file that is not a checkpoint: bad input, nothing started
"$fs" "$work/scene.toml" --set cells.membrane_file="$work/m/rbc.h5" --set run.output_dir="$work/bad" \
  --continue "$work/scene.toml" > "$work/bad2.log" 2>&1
rc=$?
[[ $rc -eq 2 && ! -e $work/bad ]] && echo "ok   not a checkpoint: exit 2, no output ($(tail -n 1 "$work/bad2.log"))" \
  || { fail "not a checkpoint: exit $rc"; cat "$work/bad2.log"; }
exit $((fails > 0))
