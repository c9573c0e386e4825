#!/usr/bin/env bash
# Issue #13, item 1: an output that cannot be written (here: a file size limit, `ulimit -f`,
# with SIGXFSZ ignored, so write(2) fails with EFBIG as it fails with ENOSPC on a full disk)
# makes the tool exit 4 naming the file and the OS error, leaves no temporary behind, and
# every file under its final name is complete: the new one, or the previous run's untouched.
# Usage: full_disk.sh <shapegen> <flowsolver>
set -u
sg=$1 fs=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }

source "$(dirname "$0")/check_outputs.sh"

# run "$@" with a file size limit of $1 kB
limited() {
  local kb=$1
  shift
  (trap '' XFSZ; ulimit -f "$kb"; exec "$@")
}

flow=(--set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5
      --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.end_time=0.002)

# flowsolver, a fresh directory, the limit hit at different files
for kb in 10 50 100; do
  out=$work/flow_$kb
  limited "$kb" "$fs" "${flow[@]}" --set run.output_dir="$out" > "$out.log" 2>&1
  rc=$?
  if [[ $rc -ne 4 ]]; then fail "flowsolver at $kb kB: exit $rc, want 4"; tail -n 3 "$out.log"; continue; fi
  grep -Eq "error: cannot write output: $out/[a-z_0-9]+\.(vtu|h5|pvd|csv).*File too large" "$out.log" \
    || { fail "flowsolver at $kb kB: message"; cat "$out.log"; }
  check_files "$out" || fail "flowsolver at $kb kB: files"
  echo "ok   flowsolver at $kb kB: $(grep -o 'cannot write output: [^:]*' "$out.log")"
done

# the previous run's files stay when the next run into the same directory fails
out=$work/flow_again
"$fs" "${flow[@]}" --set run.output_dir="$out" > "$out.log" 2>&1 || fail "flowsolver unlimited: exit $?"
sum_before=$(cd "$out" && md5sum checkpoint.h5 particles_000001.vtu)
limited 100 "$fs" "${flow[@]}" --set run.output_dir="$out" > "$out.2.log" 2>&1
rc=$?
[[ $rc -eq 4 ]] || fail "flowsolver again at 100 kB: exit $rc, want 4"
check_files "$out" || fail "flowsolver again: files"
[[ $(cd "$out" && md5sum checkpoint.h5 particles_000001.vtu) == "$sum_before" ]] \
  || fail "flowsolver again: the previous checkpoint / particles_000001.vtu changed"
echo "ok   flowsolver again at 100 kB: exit 4, the previous checkpoint kept"

# shapegen (rbc.h5 ~100 kB, rbc.vtp ~50 kB)
for kb in 20 60; do  # rbc.h5 (~100 kB) is written first
  out=$work/shape_$kb
  limited "$kb" "$sg" --set mesh.nodes=600 --set output.dir="$out" > "$out.log" 2>&1
  rc=$?
  if [[ $rc -ne 4 ]]; then fail "shapegen at $kb kB: exit $rc, want 4"; tail -n 3 "$out.log"; continue; fi
  grep -q "error: cannot write output: $out/rbc" "$out.log" || { fail "shapegen at $kb kB: message"; cat "$out.log"; }
  check_files "$out" || fail "shapegen at $kb kB: files"
  echo "ok   shapegen at $kb kB: $(grep -o 'cannot write output: [^:]*' "$out.log")"
done
[[ $fails -eq 0 ]] || exit 1
