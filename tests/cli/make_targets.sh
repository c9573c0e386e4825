#!/usr/bin/env bash
# Every study target resolves as before (issue #34): `make -n` of each target of the list below,
# with RESULTS=/R BUILD=/B and a clean environment (no MAKEFLAGS, no S6_PRESSURES or LAUNCHER of
# the caller), gives exactly the commands of tests/cli/make_targets.expected, the repository's
# path written @ROOT@. The expected file was made from the tree before the studies moved into
# pipelines/<study>/ (only the moved files' paths rewritten); after a deliberate change of a
# target's commands, regenerate it with --print and review the diff.
# Usage: make_targets.sh [SOURCE_DIR]            compare (exit 1 and the diff on a difference)
#        make_targets.sh --print [SOURCE_DIR]    print the plans instead
set -euo pipefail
print=0
if [[ ${1:-} == --print ]]; then print=1; shift; fi
src=$(cd "${1:-$(dirname "$0")/../..}" && pwd)
expected=$src/tests/cli/make_targets.expected
targets=(s0 s0-quick s0-published s1 s1-quick s2-plasma s2-plasma-quick s2-quick s3 s3-quick s4 s4-quick
         s5 s5-quick s6 s6-quick s6-smoke s7 s7-quick demo)

plans() {
  local t out rc
  for t in "${targets[@]}"; do
    rc=0
    out=$(env -i PATH="$PATH" HOME="${HOME:-/}" LC_ALL=C make -s -n -C "$src/pipelines" RESULTS=/R BUILD=/B "$t" 2>&1) || rc=$?
    echo "## $t"
    printf '%s\n' "${out//"$src"/@ROOT@}"
    echo "rc=$rc"
  done
}

if ((print)); then
  plans
  exit 0
fi
[[ -f $expected ]] || { echo "FAIL: no $expected"; exit 1; }
actual=$(mktemp)
trap 'rm -f "$actual"' EXIT
plans > "$actual"
if ! diff -u "$expected" "$actual"; then
  echo "FAIL: make -n of the study targets differs from $expected (above: - expected, + now)"
  exit 1
fi
echo "ok: make -n of ${#targets[@]} study targets gives the expected commands"
# MEMBRANE=physiological: every study in its own tree from its own rest shapes; a bad value stops make
mk() { env -i PATH="$PATH" HOME="${HOME:-/}" LC_ALL=C make -s -n -C "$src/pipelines" RESULTS=/R BUILD=/B "$@" 2>&1; }
out=$(mk s6-quick MEMBRANE=physiological)
grep -Eq -- "--set output.dir=/R/physiological/s0-quick +--set membrane.model=physiological" <<<"$out" \
  || { echo "FAIL: MEMBRANE=physiological: no physiological rest shape in: $out"; exit 1; }
grep -q -- "--study /R/physiological/s6-quick .*--membrane /R/physiological/s0-quick/rbc.h5" <<<"$out" \
  || { echo "FAIL: MEMBRANE=physiological: S6 not in its own tree"; exit 1; }
if grep -q -- "/R/s" <<<"$out"; then echo "FAIL: MEMBRANE=physiological touches the seed tree"; exit 1; fi
out=$(mk s7-quick MEMBRANE=physiological)
grep -q -- "--set membrane.model=physiological --set membrane.mu0=" <<<"$out" || { echo "FAIL: S7 physiological: $out"; exit 1; }
out=$(mk s0 MEMBRANE=bogus) && { echo "FAIL: MEMBRANE=bogus accepted"; exit 1; }
grep -q 'MEMBRANE = "bogus": expected seed or physiological' <<<"$out" || { echo "FAIL: MEMBRANE=bogus: $out"; exit 1; }
echo "ok: MEMBRANE=physiological puts every study in its own tree; MEMBRANE=bogus is refused"
