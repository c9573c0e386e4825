#!/usr/bin/env bash
# Bad input to the flowsolver program: clear message, exit code 2, no output files.
# Usage: flowsolver_errors.sh <path to flowsolver>
set -u
fs=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prog=$fs
outkey=run.output_dir
want_rc=2
source "$(dirname "$0")/expect_error.sh"

printf '[capillary]\nlenght = 50\n' >"$work/typo.toml"
expect_error unknown_key "unknown key 'capillary.lenght'; valid keys: geometry.type" "$work/typo.toml"
expect_error negative_length "key 'capillary.length': expected a positive number (um)" --set capillary.length=-5
expect_error zero_height "key 'channel.height': expected a positive number (um)" --set geometry.type=channel --set channel.height=0
expect_error corner_radius "corner_radius 0.5 um is too small for the constriction depth" --set capillary.corner_radius=0.5
expect_error too_long "outside the capillary 0 .. 57.2 um" --set capillary.narrow_length=60
expect_error too_coarse "at least 5 are required" --set capillary.constriction_diameter=2.8 --set capillary.corner_radius=7.2 --set sph.dp=0.8
expect_error bad_choice "expected one of: capillary, channel, surface" --set geometry.type=pipe
expect_error no_surface "surface file not found" --set geometry.type=surface --set surface.file="$work/none.stl"
expect_error shear_and_speed "set one of them, not both" --set geometry.type=channel --set channel.shear_stress=5 --set channel.plate_velocity=0.01
expect_error strain_without_shear "key 'run.end_strain': needs geometry.type = \"channel\" with moving plates" --set run.end_strain=3
echo "not hdf5" >"$work/bad.h5"
out=$("$fs" --resume "$work/bad.h5" 2>&1 >/dev/null); rc=$?
if [[ $rc -eq 2 && "$out" == *"not an HDF5 file"* ]]; then echo "ok   bad_checkpoint: $out"
else echo "FAIL bad_checkpoint: rc=$rc $out"; fails=$((fails + 1)); fi

if [[ $fails -ne 0 ]]; then echo "$fails failures"; exit 1; fi
echo "all flowsolver bad-input cases give their error"
