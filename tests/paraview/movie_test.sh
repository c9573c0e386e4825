#!/usr/bin/env bash
# A run you can watch: a tiny flowsolver run with one RBC and three outputs, rendered by
# `make -C pipelines movie` (scripts/make_movie.sh: pvbatch, then ffmpeg): an MP4 and a GIF with
# three frames each; a run directory without outputs is refused with exit 2.
# Usage: movie_test.sh <shapegen> <flowsolver> <repo root> <build dir>
set -euo pipefail
sg=$1 fs=$2 root=$3 build=$4
for tool in pvbatch ffmpeg ffprobe; do
  command -v $tool >/dev/null || { echo "$tool missing: run scripts/install-deps.sh --with-paraview"; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$sg" "$root/pipelines/s0/s0_quick.toml" --set output.dir="$work/s0" --set minimizer.progress_every=0 >/dev/null
"$fs" --set capillary.length=16 --set capillary.constriction_diameter=10 --set capillary.constriction_x=8 \
  --set sph.dp=0.5 --set drive.inlet_pressure=280 --set cells.layout=single \
  --set cells.membrane_file="$work/s0/rbc.h5" --set run.end_time=0.002 --set run.output_interval=0.001 \
  --set run.vtk=false --set run.output_dir="$work/run" >"$work/log"
make -s -C "$root/pipelines" -o "$build/.deps-paraview-ok" movie BUILD="$build" RUN="$work/run" MOVIE="$work/out/movie" \
  TITLE="tiny tube" > "$work/movie.log" 2>&1 || { cat "$work/movie.log"; exit 1; }
tail -n 1 "$work/movie.log"
for ext in mp4 gif; do
  n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$work/out/movie.$ext")
  [[ $n -eq 3 ]] || { echo "FAIL movie.$ext: $n frames, want 3"; exit 1; }
  echo "ok   movie.$ext: 3 frames, $(stat -c %s "$work/out/movie.$ext") bytes"
done
ls "$work/out" | grep -q tmp- && { echo "FAIL a temporary left"; exit 1; }
mkdir -p "$work/empty"
rc=0; "$root/scripts/make_movie.sh" "$work/empty" "$work/out/none" > "$work/none.log" 2>&1 || rc=$?
[[ $rc -eq 2 ]] && grep -q "no cells.pvd or particles.pvd" "$work/none.log" || { echo "FAIL empty run: exit $rc"; cat "$work/none.log"; exit 1; }
echo "ok   a run without outputs: exit 2"
