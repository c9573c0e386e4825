# Shared harness of the CLI bad-input tests (sourced). The caller sets `prog`, `work`,
# `outkey` (the config key of the output directory) and `want_rc` (0: any non-zero).
fails=0

# expect_error NAME MESSAGE-FRAGMENT ARGS...: the program must fail with the fragment in its
# message, with exit code want_rc, and leave no file in its output directory.
expect_error() {
  local name=$1 want=$2
  shift 2
  local out rc
  out=$("$prog" "$@" --set "$outkey=$work/out-$name" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -eq 0 || ($want_rc -ne 0 && $rc -ne $want_rc) ]]; then
    echo "FAIL $name: exit $rc: $out"; fails=$((fails + 1)); return
  fi
  if [[ "$out" != *"$want"* ]]; then echo "FAIL $name: message lacks '$want': $out"; fails=$((fails + 1)); return; fi
  if compgen -G "$work/out-$name/*" >/dev/null; then
    echo "FAIL $name: left output files: $(ls "$work/out-$name")"; fails=$((fails + 1)); return
  fi
  echo "ok   $name: $out"
}
