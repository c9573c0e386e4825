#!/usr/bin/env bash
# The physiological membrane set end to end: shapegen (membrane.model = physiological: the seed
# set's discocyte as the stress-free reference, WLC-POW springs) writes a membrane file that
# records the set and its spring law; the cell at rest is the discocyte (V/V0 and A/A0 = 1); the
# stretch tool (S7) at 0, 100 and 200 pN keeps its area and volume within 0.5 % (the seed set's
# volume fell to 0.43 of V0 at 200 pN) and lengthens it monotonically.
# Usage: stretch_physiological.sh <shapegen> <stretch>
set -u
sg=$1 st=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
"$sg" --set mesh.nodes=600 --set membrane.model=physiological --set output.dir="$work/m" > "$work/sg.log" 2>&1 \
  || { echo "FAIL shapegen: exit $?"; tail -n 3 "$work/sg.log"; exit 1; }
grep -q "biconcave discocyte" "$work/sg.log" || { echo "FAIL: not a discocyte: $(grep '^shape' "$work/sg.log")"; exit 1; }
"$st" --set input.membrane="$work/m/rbc.h5" --set output.dir="$work/s" --set load.force_max=200 --set load.steps=2 \
  --set load.contact_diameter=2.0 > "$work/st.log" 2>&1 || { echo "FAIL stretch: exit $?"; tail -n 3 "$work/st.log"; exit 1; }
/usr/bin/python3 - "$work/m/rbc.h5" "$work/s/stretch.csv" <<'PY'
import csv, sys, h5py
with h5py.File(sys.argv[1], "r") as h:
    cfg = h.attrs["config"] if "config" in h.attrs else h["/"].attrs.get("config_toml", "")
    cfg = cfg.decode() if isinstance(cfg, bytes) else str(cfg)
    stretching = h["moduli"].attrs["stretching"]
    stretching = stretching.decode() if isinstance(stretching, bytes) else str(stretching)
assert 'model = "physiological"' in cfg, "the membrane file's config does not record the set"
assert stretching == "wlc-pow", stretching
rows = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
bad = []
for r in rows:
    a, v = float(r["A_over_A0"]), float(r["V_over_V0"])
    if abs(a - 1) > 0.005 or abs(v - 1) > 0.005:
        bad.append(f"{r['force_pN']} pN: A/A0 {a}, V/V0 {v}")
axial = [float(r["axial_um"]) for r in rows]
if not all(b > a for a, b in zip(axial, axial[1:])):
    bad.append(f"axial not increasing: {axial}")
for b in bad:
    print("FAIL", b)
print("   ", "; ".join(f"{r['force_pN']} pN: axial {float(r['axial_um']):.3f} um, transverse {float(r['transverse_um']):.3f} um, "
                     f"A/A0 {float(r['A_over_A0']):.5f}, V/V0 {float(r['V_over_V0']):.5f}" for r in rows))
sys.exit(1 if bad else 0)
PY
rc=$?
[[ $rc -eq 0 ]] && echo "ok: the physiological cell keeps its area and volume within 0.5 % up to 200 pN"
exit $rc
