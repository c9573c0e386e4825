#!/usr/bin/env bash
# A hostile user's inputs, second round: each case a defect found on the tools and its fix.
#   crashes      a NaN in an STL surface (ASCII and binary: gmsh aborted), a radius of 1e300
#                (shapegen: segmentation fault), 100000 threads (flowsolver: segmentation fault),
#                directly and through OMP_NUM_THREADS
#   sizes        cells.count of 1e7 / 2^31-1 / 1e5 refused within a second, naming the cells
#   one writer   a second run into a directory in use exits 2 naming the holder's pid, and
#                leaves the first run's files alone; a run killed with -9 frees its directory
#   file size    a plain `ulimit -f` (SIGXFSZ not ignored by the caller): exit 4, no temporaries
#   paths        --continue with ./m.h5 against m.h5 continues; --resume from another working
#                directory writes into the run's own directory
#   exit codes   a command-line parse error exits 2 in all three tools
#   --set        a value with a line break is refused (the text after it was dropped silently)
#   checkpoint   a table of unequal columns, or a time column out of order, is refused
# Usage: reliability.sh <shapegen> <flowsolver> <stretch>
set -u
sg=$1 fs=$2 st=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*"; }
source "$(dirname "$0")/check_outputs.sh"

# expect NAME RC FRAGMENT DIR CMD...: exit RC, the fragment in stderr, nothing written in DIR
expect() {
  local name=$1 want_rc=$2 want=$3 dir=$4
  shift 4
  local out rc
  out=$("$@" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -ne $want_rc ]]; then fail "$name: exit $rc, want $want_rc: $out"; return; fi
  if [[ "$out" != *"$want"* ]]; then fail "$name: message lacks '$want': $out"; return; fi
  if [[ -n $dir ]] && compgen -G "$dir/*" >/dev/null; then fail "$name: left files: $(ls "$dir")"; return; fi
  ok "$name: $(echo "$out" | tail -n 1 | cut -c1-200)"
}

"$sg" --set mesh.nodes=162 --set output.dir="$work/m" >/dev/null 2>&1 || { fail "shapegen 162 nodes"; exit 1; }

# ---- crashes: every value checked before it reaches gmsh, OpenMP or the minimiser
/usr/bin/python3 - "$work" <<'PY'
import struct, sys
w = sys.argv[1]
v = [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0), (0, 0, 10), (10, 0, 10), (10, 10, 10), (0, 10, 10)]
f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
for name, bad in (("nan", float("nan")), ("huge", 1e30)):
    with open(f"{w}/{name}.stl", "w") as o:
        o.write("solid box\n")
        for k, t in enumerate(f):
            o.write(" facet normal 0 0 0\n  outer loop\n")
            for i in t:
                p = (bad, v[i][1], v[i][2]) if (k, i) == (3, t[0]) else v[i]
                o.write("   vertex %r %r %r\n" % p)
            o.write("  endloop\n endfacet\n")
        o.write("endsolid box\n")
    with open(f"{w}/{name}_binary.stl", "wb") as o:
        o.write(b"\0" * 80 + struct.pack("<I", len(f)))
        for k, t in enumerate(f):
            o.write(struct.pack("<3f", 0, 0, 0))
            for i in t:
                p = (v[i][0], bad, v[i][2]) if (k, i) == (5, t[1]) else v[i]
                o.write(struct.pack("<3f", *p))
            o.write(b"\0\0")
PY
for f in nan nan_binary huge huge_binary; do
  expect "stl_$f" 2 "expected a finite number within +-1e6 um" "$work/o_$f" \
    "$fs" --set geometry.type=surface --set surface.file="$work/$f.stl" --set run.output_dir="$work/o_$f"
done
# a binary STL whose header asks for 842 million triangles in 127 bytes (gmsh allocated 42 GB)
printf '2%.0s' $(seq 126) > "$work/count.stl"
expect stl_count_beyond_file 2 "binary STL: the header at offset 0 gives 842150450 triangles" "$work/o_count" \
  "$fs" --set geometry.type=surface --set surface.file="$work/count.stl" --set run.output_dir="$work/o_count"
expect radius_1e300 2 "key 'mesh.radius': expected a number in [0.001, 1000]" "$work/o_r" \
  "$sg" --set mesh.nodes=40 --set mesh.radius=1e300 --set output.dir="$work/o_r"
expect threads_100000 2 "key 'run.threads': expected a number in [0, 1024]" "$work/o_t" \
  "$fs" --set geometry.type=channel --set run.threads=100000 --set run.output_dir="$work/o_t"
expect omp_threads_100000 2 "takes OMP_NUM_THREADS, which asks for 100000 threads; at most 1024" "$work/o_omp" \
  env OMP_NUM_THREADS=100000 "$fs" --set geometry.type=channel --set run.threads=0 --set run.output_dir="$work/o_omp"
expect length_1e300 2 "key 'cells.center_x': expected a length within +-1e+06 um" "$work/o_len" \
  "$fs" --set geometry.type=channel --set cells.center_x=1e300 --set run.output_dir="$work/o_len"

# a refusal after the output directory was made leaves no directory (and no parent it made)
for t in flowsolver shapegen; do
  d=$work/made_$t/sub
  if [[ $t == flowsolver ]]; then "$fs" --set cells.layout=single --set cells.membrane_file="$work/none.h5" \
      --set run.output_dir="$d" > /dev/null 2>&1
  else "$sg" --set mesh.nodes=12 --set membrane.K_B=1e300 --set output.dir="$d" > /dev/null 2>&1; fi
  rc=$?
  [[ $rc -ne 0 && ! -e $work/made_$t ]] && ok "$t refused (exit $rc): no directory left" \
    || fail "$t: exit $rc, left $(ls -R "$work/made_$t" 2>&1 | tr '\n' ' ')"
done

# ---- sizes: the cells are in the run's size estimate, checked before anything large exists
# (the CPU time of the refusal, user + system: a machine busy with other tests stretches the wall time)
TIMEFORMAT='%U %S'
for n in 10000000 2147483647 100000; do
  expect "cells_$n" 2 "cells of 162 nodes" "$work/o_c$n" "$fs" --set cells.layout=train --set cells.count=$n \
    --set cells.membrane_file="$work/m/rbc.h5" --set run.output_dir="$work/o_c$n"
  cpu=$( { time "$fs" --set cells.layout=train --set cells.count=$n --set cells.membrane_file="$work/m/rbc.h5" \
             --set run.output_dir="$work/o_c$n" >/dev/null 2>&1; } 2>&1 | awk '{ printf "%.2f", $1 + $2 }')
  awk -v s="$cpu" 'BEGIN { exit !(s < 1.0) }' && ok "cells_$n refused after $cpu s of CPU" \
    || fail "cells_$n: refused after $cpu s of CPU (want < 1 s)"
done
expect samples 2 "time-series samples and" "$work/o_s" "$fs" --set geometry.type=channel --set run.end_time=1e6 \
  --set run.output_dir="$work/o_s"

# ---- one writer per directory
ch=(--set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5
    --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.threads=1)
"$fs" "${ch[@]}" --set run.end_time=5 --set run.output_dir="$work/busy" > "$work/busy.log" 2>&1 &
pid=$!
for _ in $(seq 200); do [[ -s $work/busy/run.lock && -e $work/busy/checkpoint.h5 ]] && break; sleep 0.1; done
sum=$(cd "$work/busy" && md5sum scene.toml)
expect second_writer 2 "in use by another run (pid $pid" "" "$fs" "${ch[@]}" --set run.end_time=0.002 --set run.output_dir="$work/busy"
expect second_resume 2 "in use by another run (pid $pid" "" "$fs" --resume "$work/busy/checkpoint.h5"
[[ $(cd "$work/busy" && md5sum scene.toml) == "$sum" ]] && ok "the first run's scene.toml untouched" || fail "scene.toml rewritten"
kill -9 $pid; wait $pid 2>/dev/null
"$fs" "${ch[@]}" --set run.end_time=0.002 --set run.output_dir="$work/busy" > "$work/after.log" 2>&1 \
  && ok "after kill -9 the directory is free" || fail "after kill -9: exit $?: $(tail -n 1 "$work/after.log")"
[[ ! -e $work/busy/run.lock ]] && ok "lock file removed at a normal end" || fail "run.lock left after a normal end"
"$sg" --set mesh.nodes=162 --set output.dir="$work/m" >/dev/null 2>&1 & spid=$!
sleep 0.3
if kill -0 $spid 2>/dev/null && [[ -e $work/m/run.lock ]]; then
  expect shapegen_second_writer 2 "in use by another run" "" "$sg" --set mesh.nodes=162 --set output.dir="$work/m"
fi
wait $spid || fail "shapegen beside a refused second writer: exit $?"

# a pipeline's run (scripts/flow_run.sh) killed with -9: its flowsolver stops too (SIGTERM:
# checkpoint, exit 130) instead of running on beside a relaunch
flow_run=$(dirname "$0")/../../scripts/flow_run.sh
printf '[geometry]\ntype = "channel"\n' > "$work/ch.toml"
"$flow_run" "$fs" "$work/fr" "$work/ch.toml" "$work/m/rbc.h5" "${ch[@]}" --set run.end_time=5 > "$work/fr.log" 2>&1 &
frpid=$!
for _ in $(seq 200); do [[ -s $work/fr/run.lock && -e $work/fr/checkpoint.h5 ]] && break; sleep 0.1; done
solver_pid=$(cat "$work/fr/run.lock" 2>/dev/null)
kill -9 $frpid; wait $frpid 2>/dev/null
for _ in $(seq 100); do kill -0 "$solver_pid" 2>/dev/null || break; sleep 0.1; done
if [[ -n $solver_pid ]] && ! kill -0 "$solver_pid" 2>/dev/null; then ok "flow_run.sh killed with -9: its flowsolver (pid $solver_pid) stopped"
else fail "flow_run.sh killed with -9: flowsolver pid '$solver_pid' still runs"; kill -9 "$solver_pid" 2>/dev/null; fi

# ---- a plain file size limit: exit 4 with the full-disk path's guarantees (SIGXFSZ ignored by the tools)
out=$work/fsz
(ulimit -f 50; exec "$fs" "${ch[@]}" --set run.end_time=0.002 --set run.output_dir="$out") > "$out.log" 2>&1
rc=$?
if [[ $rc -eq 4 ]] && grep -q "File too large" "$out.log" && check_files "$out"; then ok "ulimit -f flowsolver: exit 4, no temporaries"
else fail "ulimit -f flowsolver: exit $rc: $(tail -n 1 "$out.log")"; fi
(ulimit -f 20; exec "$sg" --set mesh.nodes=162 --set output.dir="$work/fsz_sg") > "$work/fsz_sg.log" 2>&1
rc=$?
if [[ $rc -eq 4 ]] && check_files "$work/fsz_sg"; then ok "ulimit -f shapegen: exit 4, no temporaries"
else fail "ulimit -f shapegen: exit $rc: $(tail -n 1 "$work/fsz_sg.log")"; fi
(ulimit -f 4; exec "$st" --set input.membrane="$work/m/rbc.h5" --set load.steps=1 --set output.dir="$work/fsz_st") \
  > "$work/fsz_st.log" 2>&1
rc=$?
if [[ $rc -eq 4 ]] && check_files "$work/fsz_st"; then ok "ulimit -f stretch: exit 4, no temporaries"
else fail "ulimit -f stretch: exit $rc: $(tail -n 1 "$work/fsz_st.log")"; fi

# ---- paths: files compared by what they are, not how their names are spelled
mkdir -p "$work/p" && cp "$work/m/rbc.h5" "$work/p/m.h5"
cat > "$work/p/scene.toml" <<'EOT'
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
threads = 1
vtk = false
EOT
( cd "$work/p" && "$fs" scene.toml --set cells.membrane_file=./m.h5 --set run.output_dir=run --set run.max_steps=3 \
    > a.log 2>&1 ) || fail "paths: first part exit $?"
( cd "$work/p" && "$fs" scene.toml --continue run/checkpoint.h5 --set cells.membrane_file=m.h5 --set run.output_dir=run \
    > b.log 2>&1 ) || fail "paths: --continue exit $?"
grep -q "^resumed" "$work/p/b.log" && ok "--continue with m.h5 after ./m.h5 continues" \
  || fail "--continue with m.h5 after ./m.h5: $(grep -m1 'starting afresh' "$work/p/b.log")"
mkdir -p "$work/elsewhere"
( cd "$work/p" && "$fs" scene.toml --set cells.membrane_file=m.h5 --set run.output_dir=run2 --set run.max_steps=3 \
    > c.log 2>&1 ) || fail "paths: run2 exit $?"
( cd "$work/elsewhere" && "$fs" --resume "$work/p/run2/checkpoint.h5" > d.log 2>&1 ) || fail "paths: --resume from elsewhere: exit $?"
[[ -z $(ls "$work/elsewhere" | grep -v d.log) ]] && ok "--resume from another directory writes into the run's own" \
  || fail "--resume from another directory wrote there: $(ls "$work/elsewhere")"

# ---- exit codes of command-line parse errors: 2, not CLI11's own
for t in "$sg" "$fs" "$st"; do
  expect "parse_$(basename "$t")" 2 "" "" "$t" --no-such-flag
  expect "parse_extra_$(basename "$t")" 2 "" "" "$t" a.toml b.toml
done

# ---- --set: one value on one line
nl=$'\n'
expect set_newline 2 "the value holds a line break" "$work/o_nl" "$sg" --set "mesh.nodes=162${nl}mesh.radius = 2" \
  --set output.dir="$work/o_nl"

# ---- checkpoint tables
"$fs" "${ch[@]}" --set run.end_time=0.002 --set run.output_dir="$work/ck" > /dev/null 2>&1 || fail "checkpoint run"
for what in short order; do
  cp "$work/ck/checkpoint.h5" "$work/ck_$what.h5"
  /usr/bin/python3 - "$work/ck_$what.h5" "$what" <<'PY'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r+") as h:
    s = h["series"]
    if sys.argv[2] == "short":
        v = s["dt"][()][:-1]
    else:
        v = s["time"][()][::-1].copy()
    name = "dt" if sys.argv[2] == "short" else "time"
    del s[name]
    s[name] = v
PY
done
# a run with a cell: its /cells/rows cut by one row
cp "$work/p/run2/checkpoint.h5" "$work/ck_cells.h5"
/usr/bin/python3 - "$work/ck_cells.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as h:
    v = h["cells/rows"][()][:-1]
    del h["cells/rows"]
    h["cells/rows"] = v
PY
expect checkpoint_cells_rows 2 "/cells/rows holds" "" "$fs" --resume "$work/ck_cells.h5" --set run.output_dir="$work/o_ck3"
expect checkpoint_short_column 2 "column dt holds" "" "$fs" --resume "$work/ck_short.h5" --set run.output_dir="$work/o_ck1"
expect checkpoint_time_order 2 "column time: row 1" "" "$fs" --resume "$work/ck_order.h5" --set run.output_dir="$work/o_ck2"

[[ $fails -eq 0 ]] || { echo "$fails failures"; exit 1; }
echo "all reliability cases hold"
