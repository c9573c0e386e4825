#!/usr/bin/env bash
# Bad input to the shapegen program: clear message, non-zero exit, no output files.
# Usage: shapegen_errors.sh <path to shapegen>
set -u
sg=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prog=$sg
outkey=output.dir
want_rc=0
source "$(dirname "$0")/expect_error.sh"

printf '[membrane]\nK_Z = 1\n' >"$work/unknown.toml"
printf '[membrane]\nK_S = -1e-6\n' >"$work/negmod.toml"
printf '[membrane\n' >"$work/broken.toml"
expect_error unknown_key "unknown key 'membrane.K_Z'; valid keys: mesh.nodes" "$work/unknown.toml"
expect_error negative_modulus "key 'membrane.K_S': expected a positive number (N/m)" "$work/negmod.toml"
expect_error zero_radius "key 'mesh.radius': expected a number in [0.001, 1000] (um)" --set mesh.radius=0
expect_error reduced_volume "key 'membrane.reduced_volume': expected a number in (0, 1]" --set membrane.reduced_volume=0
expect_error few_nodes "key 'mesh.nodes': expected a number in [12, 200000], got 8" --set mesh.nodes=8
expect_error no_parse "config does not parse" "$work/broken.toml"
expect_error missing_file "cannot open config file" "$work/nope.toml"
expect_error config_is_dir "is a directory; expected a TOML config file" "$work"
expect_error too_many_nodes "key 'mesh.nodes': expected a number in [12, 200000]" --set mesh.nodes=100000000
expect_error int_overflow "expected an integer within +-2147483647, got 4294967896" --set mesh.nodes=4294967896
# an output path that cannot be written: a directory under a regular file
touch "$work/file"
out=$("$sg" --set output.dir="$work/file/sub" 2>&1 >/dev/null); rc=$?
if [[ $rc -ne 0 && "$out" == *"cannot create output directory"* ]]; then echo "ok   unwritable_output: $out"
else echo "FAIL unwritable_output: rc=$rc $out"; fails=$((fails + 1)); fi

if [[ $fails -ne 0 ]]; then echo "$fails failures"; exit 1; fi
echo "all shapegen bad-input cases give their error"
