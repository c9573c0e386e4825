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
expect_error steady_needs_channel "key 'run.stop_when' = \"tank_treading_steady\": needs geometry.type = \"channel\" with cells" --set run.stop_when=tank_treading_steady
expect_error steady_tolerance "key 'run.steady_tolerance': expected a positive number" --set run.steady_tolerance=0
expect_error corner_radius "corner_radius 0.5 um is too small for the constriction depth" --set capillary.corner_radius=0.5
expect_error too_long "outside the capillary 0 .. 57.2 um" --set capillary.narrow_length=60
expect_error too_coarse "at least 5 are required" --set capillary.constriction_diameter=2.8 --set capillary.corner_radius=7.2 --set sph.dp=0.8
expect_error bad_choice "expected one of: capillary, channel, surface" --set geometry.type=pipe
expect_error no_surface "surface file not found" --set geometry.type=surface --set surface.file="$work/none.stl"
expect_error shear_and_speed "set one of them, not both" --set geometry.type=channel --set channel.shear_stress=5 --set channel.plate_velocity=0.01
expect_error strain_without_shear "key 'run.end_strain': needs geometry.type = \"channel\" with moving plates" --set run.end_strain=3
# issue #13, item 4: a scene too large is refused from its estimate, before gmsh or the seeding
expect_error huge_dp "the wall mesh would need more than 2e7 triangles" --set sph.dp=0.01
expect_error huge_channel "more memory than the limit" --set geometry.type=channel --set sph.dp=0.01
expect_error huge_h "more memory than the limit" --set sph.h_factor=100
expect_error huge_mesh "the wall mesh would need more than 2e7 triangles" --set capillary.mesh_size=0.001
expect_error huge_length "size estimate: 2.16e+09 particles" --set capillary.length=9e5
expect_error length_beyond_1m "key 'capillary.length': expected a length within +-1e+06 um" --set capillary.length=1e9
expect_error max_memory "more memory than the limit" --set run.max_memory=0.01
mkdir -p "$work/a_dir"
expect_error config_is_dir "is a directory; expected a TOML config file" "$work/a_dir"
expect_error int_overflow "expected an integer within +-2147483647" --set cells.count=4294967896
echo "not hdf5" >"$work/bad.h5"
out=$("$fs" --resume "$work/bad.h5" 2>&1 >/dev/null); rc=$?
if [[ $rc -eq 2 && "$out" == *"not an HDF5 file"* ]]; then echo "ok   bad_checkpoint: $out"
else echo "FAIL bad_checkpoint: rc=$rc $out"; fails=$((fails + 1)); fi

# issue #13, item 3: garbage surface files (gmsh threw a std::string: SIGABRT)
head -c 3000 /dev/urandom >"$work/garbage.stl"
head -c 3000 /dev/urandom >"$work/garbage.msh"
expect_error garbage_stl "garbage.stl: binary STL: the header at offset 0 gives" --set geometry.type=surface --set surface.file="$work/garbage.stl"
expect_error garbage_msh "garbage.msh: gmsh cannot read it" --set geometry.type=surface --set surface.file="$work/garbage.msh"
# a well-formed STL (a tetrahedron) with a NaN corner (fuzz_surface found non-finite coordinates
# going into the node merge; gmsh 4.11's STL reader itself already leaves this one open)
{ echo "solid t"
  for f in "0 0 0|1 0 0|0 1 0" "0 0 0|0 0 1|1 0 0" "0 0 0|0 1 0|0 0 nan" "1 0 0|0 0 1|0 1 0"; do
    echo " facet normal 0 0 0"; echo "  outer loop"
    IFS='|' read -r a b c <<<"$f"; echo "   vertex $a"; echo "   vertex $b"; echo "   vertex $c"
    echo "  endloop"; echo " endfacet"
  done; echo "endsolid t"; } >"$work/nan.stl"
expect_error nan_stl "nan.stl:20: vertex: coordinate nan: expected a finite number within +-1e6 um" --set geometry.type=surface --set surface.file="$work/nan.stl"

# a surface file of another format is refused before gmsh opens it: gmsh reads an unknown
# extension as a .geo script, whose SystemCall runs a shell command
printf 'SystemCall "touch %s";\n' "$work/geo_ran" >"$work/script.geo"
expect_error geo_surface "script.geo: a surface file must be an STL (.stl) or a gmsh mesh (.msh); got '.geo'" --set geometry.type=surface --set surface.file="$work/script.geo"
if [ -e "$work/geo_ran" ]; then echo "FAIL geo_surface: the .geo script ran"; fails=$((fails + 1)); fi

# an MSH 2.2 file with a partitioned element: gmsh 4.8's reader segfaults in its partition
# conversion (found by fuzz_surface_file); the file is read in a child process, so the run
# ends with an error naming it
printf '%s\n' '$MeshFormat' '2.2 0 8' '$Nodes' 8 '1 0 0 0' '2 10 0 0' '3 10 10 0' '4 0 10 0' '5 0 2 05' \
  '6 10 0 10' '7 10 10 10' '8 0 10 10' '$Elements' '7 2 2 1 1 2 3 7' '8 2 8 2 2 1 1 2 7 6' '9 2 2 1 1 3 4 8' \
  '10 21 6 5' '8 2 2 1 1 2 7 6' '9 2 2 1 1 3 4 8' '10 2 2 1 1 3 8 7' '11 2 2 1 1 4 1 5' '12 2 2 1 1 4 5 8' >"$work/partition.msh"
expect_error msh_reader_crash "partition.msh: gmsh's reader crashed (SIGSEGV, signal 11)" --set geometry.type=surface --set surface.file="$work/partition.msh"

# issue #13, item 3: checkpoints with out-of-range values (a species of 9 corrupted the heap)
ck=$work/ck
"$fs" --set geometry.type=channel --set channel.length=6 --set channel.height=5 --set channel.width=5 \
  --set channel.plate_velocity=0.01 --set sph.dp=0.5 --set run.end_time=0.0005 --set run.vtk=false \
  --set run.output_dir="$ck" >/dev/null 2>&1 || { echo "FAIL: the checkpoint for the bad-checkpoint cases"; fails=$((fails + 1)); }
bad_checkpoint() {  # NAME MESSAGE-FRAGMENT PYTHON-STATEMENT (h: the open h5py.File)
  local name=$1 want=$2 edit=$3
  cp "$ck/checkpoint.h5" "$work/$name.h5"
  /usr/bin/python3 -c "import h5py, numpy as np
h = h5py.File('$work/$name.h5', 'r+')
$edit
h.close()"
  local out rc
  out=$("$fs" --resume "$work/$name.h5" --set run.output_dir="$work/out-$name" 2>&1 >/dev/null); rc=$?
  if [[ $rc -eq 2 && "$out" == *"$want"* ]]; then echo "ok   $name: $out"
  else echo "FAIL $name: rc=$rc (want 2, '$want'): $out"; fails=$((fails + 1)); fi
}
bad_checkpoint ck_species "field species: particle 3 holds 9" "h['particles/species'][3] = 9"
bad_checkpoint ck_cell "field cell: particle 0 holds 7" "h['particles/cell'][0] = 7"
bad_checkpoint ck_nan_x "field x: particle 5 holds a non-finite value" "h['particles/x'][5] = np.nan"
bad_checkpoint ck_dup_id "appears twice" "h['particles/id'][1] = h['particles/id'][0]"
bad_checkpoint ck_time "out of range (time nan" "h.attrs['time_us'] = np.nan"
bad_checkpoint ck_steps "out of range" "h.attrs['steps'] = np.int64(-4)"
bad_checkpoint ck_mass "mass and density must be positive" "h['particles/m'][2] = 0.0"
bad_checkpoint ck_dp "dp_um" "h.attrs['dp_um'] = 7.0"
bad_checkpoint ck_box_len "differ from the scene's box" "h['box/hi'][0] = 1.1e259"
bad_checkpoint ck_box_per "differ from the scene's box" "h['box/periodic'][1] = 1"

if [[ $fails -ne 0 ]]; then echo "$fails failures"; exit 1; fi
echo "all flowsolver bad-input cases give their error"
