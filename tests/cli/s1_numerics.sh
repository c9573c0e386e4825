#!/usr/bin/env bash
# bench/s1_numerics.sh (issue #35's table of S1 DI under numerical variants) at a tiny strain:
# one row per case with exit 0 and a DI, a case that fails (an unknown choice) reported with its
# non-zero exit and no DI, and a malformed case name refused.
# Usage: s1_numerics.sh <flowsolver> <shapegen> <source dir>
set -u
fs=$1 sg=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
"$sg" --set mesh.nodes=162 --set output.dir="$work/s0" >"$work/s0.log" 2>&1 \
  || { echo "FAIL shapegen: $(tail -3 "$work/s0.log")"; exit 1; }
out=$(RBC_STRAIN=0.01 RBC_THREADS=1 "$src/bench/s1_numerics.sh" "$fs" "$work/s0/rbc.h5" "$work/runs" \
  "m:sph.sound_speed=6" "d:sph.sound_speed=6,sph.density_diffusion_form=delta-sph" \
  "bad:sph.density_diffusion_form=nonsense" 2>&1) || fail "exit $?: $out"
echo "$out"
echo "$out" | grep -Eq '^\| m \| sph.sound_speed=6 \| 0 \| [0-9]+\.[0-9]{4}@0\.0010ms \| [01]\.[0-9]{5} \|' || fail "no row for m"
echo "$out" | grep -Eq '^\| d \| .* \| 0 \| [0-9]+\.[0-9]{4}@0\.0010ms \|' || fail "no row for d"
echo "$out" | grep -Eq '^\| bad \| .* \| 2 \| - \| - \|' || fail "the bad case is not reported as failed"
RBC_STRAIN=0.01 "$src/bench/s1_numerics.sh" "$fs" "$work/s0/rbc.h5" "$work/runs" "a b:x=1" >/dev/null 2>&1 && fail "a bad case name ran"
[ "$fails" -eq 0 ] && echo "s1_numerics: ok"
exit "$fails"
