#!/usr/bin/env bash
# Issue #10: the S3, S4 and S5 pipelines end to end through make, at a reduced size (their own
# scenes, a few microseconds of flow): every output file is made, the reports' numbers agree
# with the runs' own cells.h5, and a second make runs nothing again.
# Usage: study_pipelines.sh <source dir> <build dir>
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
common=(-C "$src/pipelines" BUILD="$build" RESULTS="$work" RUN_THREADS=2)
s3=(s3-quick S3_L1S="11.4" S3_SET="run.end_time=0.004 run.vtk=false")
s4=(s4-quick S4_FACTORS="1 10" S4_TMAX=0.004 S4_REST_TIME=0.002 S4_FRAME_TIMES="0 0.002"
    S4_SET="run.output_interval=0.002")
s5=(s5-quick S5_FRAMES=3 S5_SET="run.end_time=0.004 run.output_interval=0.002")
make "${common[@]}" "${s3[@]}" "${s4[@]}" "${s5[@]}" > "$work/make.log" 2>&1 || { tail -n 60 "$work/make.log"; exit 1; }
fail() { echo "FAIL: $*"; exit 1; }
for f in s3-quick/s3.csv s3-quick/s3.md s3-quick/s3_di.png \
         s4-quick/s4.csv s4-quick/s4_summary.csv s4-quick/s4.md s4-quick/s4_energy.png s4-quick/s4_vs_kb.png \
         s5-quick/s5.csv s5-quick/s5.md s5-quick/s5_series.png s5-quick/s5_frames.png; do
  [[ -s $work/$f ]] || fail "no $f"
done
if command -v pvbatch >/dev/null && [[ -d $build/paraview-python/usr/lib/python3/dist-packages/paraview ]]; then
  [[ -s $work/s4-quick/s4_shapes.png ]] || fail "pvbatch is there but no s4_shapes.png"
  [[ $(ls "$work"/s4-quick/frames/kb_*_*.png | wc -l) -eq 4 ]] || fail "not 2 x 2 rendered frames"
fi
/usr/bin/python3 - "$work" <<'PY'
import csv, math, re, sys
import h5py
w = sys.argv[1]


def h5cells(run):
    with h5py.File(f"{run}/cells.h5", "r") as f:
        return {k: f["cells"][k][()] for k in f["cells"]}


def close(a, b, what):
    assert math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9), f"{what}: report {a} != cells.h5 {b}"

# S3: the table's max DI is the largest DI of cell 1
h = h5cells(f"{w}/s3-quick/l1_11.4")
di = max(d for d, c in zip(h["DI"], h["cell"]) if c == 1)
row = [l for l in open(f"{w}/s3-quick/s3.md") if l.startswith("| 11.4 |")][0].split("|")
close(float(row[3]), round(di, 4), "S3 max DI")
assert "stopped at the time cap" in row[2], row

# S4: per factor the mean over the cells of their largest total energy, and x10 above x1
summ = {r["kb_factor"]: r for r in csv.DictReader(open(f"{w}/s4-quick/s4_summary.csv"))}
assert set(summ) == {"1", "10"}, summ
for f in ("1", "10"):
    h = h5cells(f"{w}/s4-quick/kb_{f}")
    cells = sorted(set(int(c) for c in h["cell"]))
    assert len(cells) == 5, cells
    t_c = float(summ[f]["t_common_ms"])
    per = [max(e for e, c, t in zip(h["energy_total"], h["cell"], h["time"]) if c == k and t <= t_c + 1e-12)
           for k in cells]
    close(float(summ[f]["mean_max_E_total_J_common"]), sum(per) / len(per), f"S4 x{f} mean max E_total")
    ratio = []
    for k in cells:
        eb = [e for e, c, t in zip(h["energy_bending"], h["cell"], h["time"]) if c == k and t <= t_c + 1e-12]
        ratio.append(max(eb) / eb[0])
    close(float(summ[f]["mean_max_EB_ratio_common"]), sum(ratio) / len(ratio), f"S4 x{f} mean max E_B/E_B(0)")
    assert summ[f]["rest_state"] == "finished", summ[f]
assert float(summ["10"]["mean_max_E_total_J_common"]) > float(summ["1"]["mean_max_E_total_J_common"]), summ
print("ok: S4 mean max E_total x1", summ["1"]["mean_max_E_total_J_common"], "x10", summ["10"]["mean_max_E_total_J_common"])

# S5: per cell the max DI, and the frame table's rear depths are cells.h5's at those times
h = h5cells(f"{w}/s5-quick/run")
md = open(f"{w}/s5-quick/s5.md").read()
for k in (1, 2, 3):
    di = max(d for d, c in zip(h["DI"], h["cell"]) if c == k)
    m = re.search(rf"^\| {k} \| ([0-9.]+) \|", md, re.M)
    assert m, f"S5: no row of cell {k}"
    close(float(m.group(1)), round(di, 4), f"S5 cell {k} max DI")
rd = {(round(t, 6), int(c)): v for t, c, v in zip(h["time"], h["cell"], h["rear_depth"])}
frames = re.findall(r"^\| ([0-9.]+) \| (\d) \| [-0-9.]+ \| ([-0-9.]+) \| (\w+)", md, re.M)
assert len(frames) == 9, frames
for t, c, v, word in frames:
    near = min(rd, key=lambda key: (key[1] != int(c), abs(key[0] - float(t))))
    close(float(v), round(rd[near], 3), f"S5 rear depth of cell {c} at {t} ms")
    assert (word == "parachute") == (float(v) > 0), (t, c, v, word)
print("ok: S3, S4, S5 reports agree with their runs' cells.h5")
PY
before=$(cat "$work"/s3-quick/*/wall_seconds "$work"/s4-quick/*/wall_seconds "$work"/s5-quick/*/wall_seconds | wc -l)
make "${common[@]}" "${s3[@]}" "${s4[@]}" "${s5[@]}" > "$work/make2.log" 2>&1 || { tail -n 40 "$work/make2.log"; exit 1; }
after=$(cat "$work"/s3-quick/*/wall_seconds "$work"/s4-quick/*/wall_seconds "$work"/s5-quick/*/wall_seconds | wc -l)
[[ $before -eq $after ]] || fail "the second make ran a run again"
echo "ok: the second make ran nothing again"
