#!/usr/bin/env bash
# No needless reruns (issue #34, item 4), through make: `make -C pipelines s2-quick` is stopped
# (SIGTERM to its process group: flowsolver writes its checkpoint) once its run steps; then the
# shapegen binary is made newer (what every commit's relink does) and make run again: shapegen
# reruns (its stamp rbc.h5.checked is older than the binary), keeps rbc.h5 (same cells: bytes and
# time stamp unchanged), and the run resumes from its checkpoint (flow_run.sh, flowsolver
# --continue) instead of starting afresh. A third make -n plans no shapegen run.
# Copies of the built binaries in a scratch BUILD (so that touching them leaves the build tree
# alone), make -o build (no cmake), RESULTS in a scratch folder, one thread.
# Usage: s2_quick_resume.sh <source dir> <build dir>
set -u
src=$1 build=$2
work=$(mktemp -d)
pg=
cleanup() {
  [[ -n $pg ]] && kill -TERM -- "-$pg" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*"; }
B=$work/B R=$work/R
mkdir -p "$B/shapegen" "$B/flowsolver"
cp "$build/shapegen/shapegen" "$B/shapegen/" && cp "$build/flowsolver/flowsolver" "$B/flowsolver/" || exit 1
export OMP_NUM_THREADS=1
mk() { env -u MAKEFLAGS -u MAKELEVEL make -C "$src/pipelines" -o build RESULTS="$R" BUILD="$B" "$@"; }

# make in its own process group, until `pattern` is in its log (or it ends, or 90 s pass); then
# SIGTERM to the group and wait for every process of it
make_until() {
  local log=$1 pattern=$2
  setsid env -u MAKEFLAGS -u MAKELEVEL make -C "$src/pipelines" -o build RESULTS="$R" BUILD="$B" s2-quick > "$log" 2>&1 &
  pg=$!
  local t=0
  while ! grep -q -- "$pattern" "$log" && kill -0 "$pg" 2>/dev/null && ((t < 450)); do
    sleep 0.2
    t=$((t + 1))
  done
  grep -q -- "$pattern" "$log" || { fail "'$pattern' not in the log after $((t / 5)) s:"; tail -n 15 "$log"; }
  kill -TERM -- "-$pg" 2>/dev/null
  t=0
  while kill -0 -- "-$pg" 2>/dev/null && ((t < 300)); do
    sleep 0.2
    t=$((t + 1))
  done
  pg=
}
snapshot() { echo "$(sha1sum < "$R/s0-quick/rbc.h5" | cut -c1-16) $(stat -c %.9Y "$R/s0-quick/rbc.h5")"; }

# 1. a fresh s2-quick: the membrane made, the run started, stopped once it steps
make_until "$work/make1.log" "^step "
run=$R/s2-quick
[[ -f $run/checkpoint.h5 && ! -f $run/done ]] && grep -q "interrupted by SIGTERM" "$work/make1.log" \
  && ok "the first make was stopped: checkpoint written, no done stamp" \
  || { fail "no stopped run after the first make:"; tail -n 10 "$work/make1.log"; exit 1; }
before=$(snapshot)

# 2. the shapegen binary newer (a commit's relink), make again: membrane kept, run resumed
sleep 1.1
touch "$B/shapegen/shapegen"
make_until "$work/make2.log" "resumed .* at step"
grep -q "rbc.h5: kept, with its time stamp" "$work/make2.log" \
  && ok "shapegen reran and kept the membrane file: $(grep -o 'membrane digest [0-9a-f]*' "$work/make2.log" | head -n 1)" \
  || { fail "shapegen did not rerun or did not keep rbc.h5:"; grep -i "shapegen\|rbc.h5" "$work/make2.log" | head; }
[[ $(snapshot) == "$before" ]] && ok "rbc.h5 unchanged: bytes and time stamp ($before)" \
  || fail "rbc.h5 changed: before '$before', now '$(snapshot)'"
grep -q "resumed .* at step" "$work/make2.log" && ! grep -q "starting afresh" "$work/make2.log" \
  && ok "the stopped run resumed: $(grep -o 'resumed .* at step [0-9]*' "$work/make2.log" | sed "s|$work|<tmp>|")" \
  || { fail "the run did not resume:"; grep -i "afresh\|continu\|resumed" "$work/make2.log" | head; }

# 3. nothing of S0 left to do
plan=$(mk -n s2-quick 2>&1)
! grep -q "shapegen" <<< "$plan" && ok "make -n s2-quick plans no shapegen run" \
  || { fail "make -n s2-quick still plans shapegen:"; grep shapegen <<< "$plan"; }

[[ $fails -eq 0 ]] || { echo "$fails failure(s)"; exit 1; }
echo "all ok"
