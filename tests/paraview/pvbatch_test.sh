#!/usr/bin/env bash
# Opens a real flowsolver run with one RBC in ParaView's pvbatch: point counts, arrays and time
# steps of particles.pvd and cells.pvd, the wall surface; then renders a snapshot PNG.
# Usage: pvbatch_test.sh <shapegen> <flowsolver> <repo root> <build dir>
set -euo pipefail
sg=$1 fs=$2 root=$3 build=$4
pypath="$build/paraview-python/usr/lib/python3/dist-packages"
if ! command -v pvbatch >/dev/null || [[ ! -d "$pypath/paraview" ]]; then
  echo "pvbatch or paraview.simple missing: run scripts/install-deps.sh --with-paraview"; exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$sg" "$root/pipelines/s0/s0_quick.toml" --set output.dir="$work/s0" --set minimizer.progress_every=0 >/dev/null
"$fs" --set capillary.length=16 --set capillary.constriction_diameter=10 --set capillary.constriction_x=8 \
  --set sph.dp=0.5 --set drive.inlet_pressure=280 --set cells.layout=single \
  --set cells.membrane_file="$work/s0/rbc.h5" --set run.end_time=0.002 --set run.output_interval=0.001 \
  --set run.output_dir="$work/run" >"$work/log"
moving=$(sed -n 's/^particles: \([0-9]*\) moving.*/\1/p' "$work/log")
echo "flowsolver run: $moving moving particles"
export PYTHONPATH="$pypath${PYTHONPATH:+:$PYTHONPATH}"
pvbatch "$root/tests/paraview/check_run.py" "$work/run" 3 "$moving" 600
# Xvfb resets when its last client disconnects, and pvbatch's start-up probes connect and
# disconnect: its render window then met a resetting server ("bad X server connection", half the
# tries on a loaded machine), hence -noreset. One retry is kept, with the error shown.
render() { xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch "$root/scripts/render_snapshot.py" "$work/run" "$work/snap.png"; }
if ! render >"$work/render.log" 2>&1; then
  echo "render failed once:"; cat "$work/render.log"; sleep 2
  render
fi
size=$(stat -c %s "$work/snap.png")
[[ $size -gt 10000 ]] || { echo "snapshot too small: $size bytes"; exit 1; }
echo "snapshot rendered: $size bytes"
