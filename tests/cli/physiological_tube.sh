#!/usr/bin/env bash
# Issue #31: the physiological membrane set in flow. A 600-node physiological cell, made as
# `make MEMBRANE=physiological` makes it (shapegen with the S0 quick preset and membrane.model =
# physiological: WLC-POW springs, K_A 0.45 N/m, the stress-free reference from the seed
# discocyte; the preset once pinned the seed set's moduli and made a hybrid), pushed along a straight periodic 10 um tube at the S2 pressure gradient for
# 0.2 ms, as CellVolume.CellInStraightTubeKeepsVolumeAndArea does for the seed set: its volume
# within 0.5 % of V_rest and its area within 0.2 % of A0 at every sample (the seed set is allowed
# 2 %: its area moduli are 1/90 of these), no fluid particle on the wrong side, and it moved.
# Usage: physiological_tube.sh <shapegen> <flowsolver> <source dir>
set -u
sg=$1 fs=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$sg" "$src/pipelines/s0/s0_quick.toml" --set membrane.model=physiological --set output.dir="$work/m" >"$work/sg.log" 2>&1 \
  || { echo "FAIL shapegen: $(tail -3 "$work/sg.log")"; exit 1; }
grep -q "biconcave discocyte" "$work/sg.log" || { echo "FAIL: no discocyte: $(tail -3 "$work/sg.log")"; exit 1; }
if grep -q "given, instead of the physiological set's" "$work/sg.log"; then
  echo "FAIL: the S0 preset overrides the physiological set: $(grep "instead of" "$work/sg.log")"; exit 1
fi
/usr/bin/python3 - "$work/m/rbc.h5" <<'PY' || exit 1
import sys, h5py
cfg = h5py.File(sys.argv[1], "r").attrs["config"].decode()
want = {"K_A": 0.45, "K_a": 0.03, "K_V": 1e4, "mu0": 6.3e-6, "kappa": 2.4e-19}
got = {l.split("=")[0].strip(): float(l.split("=")[1]) for l in cfg.splitlines()
       if "=" in l and l.split("=")[0].strip() in want}
bad = {k: got.get(k) for k in want if got.get(k) is None or abs(got[k] - want[k]) > 1e-9 * want[k]}
if bad:
    sys.exit(f"FAIL: the membrane file's moduli are not the physiological set's: {bad}")
PY
"$fs" --set capillary.length=20 --set capillary.constriction_diameter=10 --set capillary.constriction_x=10 \
  --set sph.dp=0.5 --set cells.layout=single --set cells.center_x=8 --set cells.membrane_file="$work/m/rbc.h5" \
  --set drive.inlet_pressure=349.65 --set run.end_time=0.2 --set run.output_interval=0.02 --set run.vtk=false \
  --set run.checkpoint_interval=0 --set run.threads=2 --set run.output_dir="$work/run" >"$work/run.log" 2>&1 \
  || { echo "FAIL flowsolver: exit $?: $(tail -3 "$work/run.log")"; exit 1; }
/usr/bin/python3 - "$work/run" <<'PY'
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(l for l in open(f"{d}/cells.csv") if not l.startswith("#")))
ev = list(csv.DictReader(l for l in open(f"{d}/cell_events.csv") if not l.startswith("#")))
dv = max(abs(float(r["V_over_Vrest"]) - 1) for r in rows)
da = max(abs(float(r["A_over_A0"]) - 1) for r in rows)
wrong = max(int(float(r["wrong_side"])) for r in rows)
moved = float(ev[0]["x_path_um"]) - 8.0
print(f"physiological tube, 0.2 ms: {len(rows)} samples, worst |V/V_rest - 1| {dv:.4f}, worst |A/A0 - 1| {da:.5f}, "
      f"wrong side {wrong}, moved {moved:.2f} um, DI at the end {float(rows[-1]['DI']):.4f}")
fails = [m for ok, m in ((dv <= 0.005, "volume"), (da <= 0.002, "area"), (wrong == 0, "wrong side"),
                         (moved > 5.0, "did not flow"), (float(rows[-1]["time_ms"]) >= 0.2 - 1e-9, "end time"))
         if not ok]
if fails:
    print("FAIL " + ", ".join(fails))
    sys.exit(1)
print("physiological_tube: ok")
PY
