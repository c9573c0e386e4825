#!/bin/bash
# A flowsolver run as a movie: every output rendered with pvbatch (scripts/render_movie.py: the
# snapshot style, camera on the cells, case and time on each frame), then an MP4 (H.264) and a
# small GIF assembled with ffmpeg.
#   make_movie.sh RUN_DIR OUT_BASE [TITLE]    -> OUT_BASE.mp4, OUT_BASE.gif
# FPS (frames per second, default 8) and GIF_WIDTH (pixels, default 480) are environment knobs.
# Needs pvbatch, xvfb-run and ffmpeg (scripts/install-deps.sh --with-paraview) and paraview.simple
# on PYTHONPATH (build/paraview-python/..., set here when BUILD is given). The two files appear
# under their final names only when both are complete.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 RUN_DIR OUT_BASE [TITLE]" >&2
  exit 2
fi
run=$1 out=$2 title=${3:-$(basename "$run")}
here=$(cd "$(dirname "$0")" && pwd)
build=${BUILD:-$here/../build}
fps=${FPS:-8} width=${GIF_WIDTH:-480}
for tool in pvbatch xvfb-run ffmpeg; do
  command -v "$tool" >/dev/null || { echo "make_movie: $tool missing: scripts/install-deps.sh --with-paraview" >&2; exit 2; }
done
[[ -f $run/cells.pvd || -f $run/particles.pvd ]] || { echo "make_movie: $run: no cells.pvd or particles.pvd" >&2; exit 2; }
[[ $fps =~ ^[0-9]+$ && $fps -ge 1 && $width =~ ^[0-9]+$ && $width -ge 16 ]] \
  || { echo "make_movie: FPS ($fps) and GIF_WIDTH ($width) must be positive integers" >&2; exit 2; }
export PYTHONPATH="$build/paraview-python/usr/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch "$here/render_movie.py" "$run" "$tmp/frames" "$title"
n=$(ls "$tmp/frames" | wc -l)
[[ $n -ge 1 ]] || { echo "make_movie: no frame rendered" >&2; exit 1; }
mkdir -p "$(dirname "$out")"
ffmpeg -loglevel error -y -framerate "$fps" -i "$tmp/frames/frame_%05d.png" -c:v libx264 -pix_fmt yuv420p \
  -vf "pad=ceil(iw/2)*2:ceil(ih/2)*2" "$tmp/movie.mp4"
ffmpeg -loglevel error -y -framerate "$fps" -i "$tmp/frames/frame_%05d.png" \
  -vf "scale=$width:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64[p];[b][p]paletteuse" "$tmp/movie.gif"
# each file complete under a temporary name beside its final one, then renamed (atomic there)
for ext in mp4 gif; do cp "$tmp/movie.$ext" "$out.$ext.tmp-$$"; done
for ext in mp4 gif; do mv "$out.$ext.tmp-$$" "$out.$ext"; done
echo "make_movie: $n frames -> $out.mp4 ($(stat -c %s "$out.mp4") bytes), $out.gif ($(stat -c %s "$out.gif") bytes)"
