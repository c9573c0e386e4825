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
