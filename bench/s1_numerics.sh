#!/bin/bash
# S1 quick at 10 Pa to strain 0.5 (0.05 ms) under numerical variants: the DI and the cell's
# V/V_rest at the end, and the wall time of each run (issue #35: results that must not depend
# on the sound speed or the density diffusion). One flowsolver run per case, one after the other.
#   bench/s1_numerics.sh FLOWSOLVER MEMBRANE_H5 OUT_DIR [CASE ...]
# A CASE is "name:key=value,key=value" (scene overrides); without CASEs, the default matrix
# below. Prints a markdown table (name, overrides, exit code, DI, V/V_rest, wall s); each run's
# log and outputs stay in OUT_DIR/<name>. Threads: RBC_THREADS (default 2); strain: RBC_STRAIN
# (default 0.5; the test runs 0.01).
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 FLOWSOLVER MEMBRANE_H5 OUT_DIR [name:key=value,... ...]" >&2
  exit 2
fi
solver=$1 membrane=$2 out=$3
shift 3
root=$(cd "$(dirname "$0")/.." && pwd)
cases=("$@")
if [[ ${#cases[@]} -eq 0 ]]; then
  cases=()
  for form in molteni delta-sph; do
    for d in 0.05 0.1 0.2; do cases+=("${form}_c6_d$d:sph.sound_speed=6,sph.density_diffusion=$d,sph.density_diffusion_form=$form"); done
    for c in 10.63 20; do cases+=("${form}_c${c}_d0.1:sph.sound_speed=$c,sph.density_diffusion=0.1,sph.density_diffusion_form=$form"); done
  done
  cases+=("none_c6:sph.sound_speed=6,sph.density_diffusion=0")
fi
mkdir -p "$out"
echo "| case | overrides | exit | DI at the end | V/V_rest | wall s |"
echo "|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
  name=${c%%:*} over=${c#*:}
  [[ $name =~ ^[A-Za-z0-9._-]+$ ]] || { echo "$0: case name '$name': letters, digits, . _ - only" >&2; exit 2; }
  sets=()
  IFS=',' read -ra kv <<<"$over"
  for s in "${kv[@]}"; do sets+=(--set "$s"); done
  dir=$out/$name
  rm -rf "$dir"
  start=$(date +%s.%N)
  rc=0
  "$solver" "$root/pipelines/s1/s1_quick.toml" --set cells.membrane_file="$membrane" --set run.output_dir="$dir" \
    --set channel.shear_stress=10 --set run.end_strain="${RBC_STRAIN:-0.5}" --set run.output_interval=0.005 \
    --set run.threads="${RBC_THREADS:-2}" "${sets[@]}" >"$dir.log" 2>&1 || rc=$?
  wall=$(python3 -c "import sys; print(float(sys.argv[1]) - float(sys.argv[2]))" "$(date +%s.%N)" "$start")
  read -r di v <<<"$(python3 - "$dir/cells.csv" <<'PY'
import csv, sys
try:
    rows = list(csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith('#')))
    r = rows[-1]
    print(f"{float(r['DI']):.4f}@{float(r['time_ms']):.4f}ms {float(r['V_over_Vrest']):.5f}")
except (OSError, KeyError, IndexError, ValueError):
    print("- -")
PY
)"
  printf '| %s | %s | %s | %s | %s | %.0f |\n' "$name" "$over" "$rc" "$di" "$v" "$wall"
done
