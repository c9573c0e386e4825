#!/usr/bin/env bash
# Bad input to the shapegen program: clear message, non-zero exit, no output files.
# Usage: shapegen_errors.sh <path to shapegen>
set -u
sg=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0

expect_error() {  # name, expected message fragment, args...
  local name=$1 want=$2
  shift 2
  local out rc
  out=$("$sg" "$@" --set output.dir="$work/out-$name" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -eq 0 ]]; then
    echo "FAIL $name: exit 0"; fails=$((fails + 1)); return
  fi
  if [[ "$out" != *"$want"* ]]; then
    echo "FAIL $name: message lacks '$want': $out"; fails=$((fails + 1)); return
  fi
  if compgen -G "$work/out-$name/*" >/dev/null; then
    echo "FAIL $name: left output files: $(ls "$work/out-$name")"; fails=$((fails + 1)); return
  fi
  echo "ok   $name: $out"
}

printf '[membrane]\nK_Z = 1\n' >"$work/unknown.toml"
printf '[membrane]\nK_S = -1e-6\n' >"$work/negmod.toml"
printf '[membrane\n' >"$work/broken.toml"
expect_error unknown_key "unknown key 'membrane.K_Z'; valid keys: mesh.nodes" "$work/unknown.toml"
expect_error negative_modulus "key 'membrane.K_S': expected a positive number (N/m)" "$work/negmod.toml"
expect_error zero_radius "key 'mesh.radius': expected a positive number (um)" --set mesh.radius=0
expect_error reduced_volume "key 'membrane.reduced_volume': expected a number in (0, 1]" --set membrane.reduced_volume=0
expect_error few_nodes "key 'mesh.nodes': expected an integer >= 12" --set mesh.nodes=8
expect_error no_parse "config does not parse" "$work/broken.toml"
expect_error missing_file "cannot open config file" "$work/nope.toml"
# an output path that cannot be written: a directory under a regular file
touch "$work/file"
out=$("$sg" --set output.dir="$work/file/sub" 2>&1 >/dev/null); rc=$?
if [[ $rc -ne 0 && "$out" == *"cannot create output directory"* ]]; then echo "ok   unwritable_output: $out"
else echo "FAIL unwritable_output: rc=$rc $out"; fails=$((fails + 1)); fi

if [[ $fails -ne 0 ]]; then echo "$fails failures"; exit 1; fi
echo "all shapegen bad-input cases give their error"
