#!/usr/bin/env bash
# Issue #11: a reduced S6 sweep end to end through make (pipelines/s6/s6.mk, preset smoke: one RBC,
# 20 um capillary, dp 0.5, corner radius 2 um so that the narrow neck fits): two diameters at
# one pressure, 8.4 um (passes, with its outlet time)
# and 2.8 um (not through by the cap: the neck throttles the plasma, README "S6"), then the
# report; a second make runs nothing again. Before it: a bisection from S6_PREVIOUS alone makes the
# rest shape first (make -n), and grid runs that S6_PREVIOUS covers are not run.
# Usage: s6_pipeline.sh <source dir> <build dir>
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(-C "$src/pipelines" s6-smoke BUILD="$build" RESULTS="$work" S6_PRESSURES=350 S6_DIAMETERS="8.4 2.8"
      S6_TMAX=0.11 S6_TOL=10 S6_R=2 RUN_THREADS=2)
# A bisection from an earlier report alone (no grid diameters) in a fresh results folder must
# make the rest shape before it runs (make -n: the plan only, in order).
printf 'p_in_Pa,d_c_um,outcome,t_outlet_ms,wall_s,version,background_pressure_Pa,t_max_ms\n350,8.4,passed,0.2,1,v,350,0.11\n350,2.8,not passed by T_max,,1,v,350,0.11\n' > "$work/previous.csv"
plan=$(make -n -C "$src/pipelines" s6-smoke BUILD="$build" RESULTS="$work/fresh" S6_PRESSURES=350 S6_DIAMETERS= \
       S6_PREVIOUS="$work/previous.csv" 2>&1) || { echo "$plan" | tail -n 20; exit 1; }
shape_line=$(echo "$plan" | grep -n "shapegen .*s0_quick.toml" | head -n 1 | cut -d: -f1)
bisect_line=$(echo "$plan" | grep -n "s6.py bisect" | head -n 1 | cut -d: -f1)
[[ -n $shape_line && -n $bisect_line && $shape_line -lt $bisect_line ]] \
  || { echo "FAIL: the bisection from S6_PREVIOUS does not make the rest shape first"; echo "$plan" | tail -n 20; exit 1; }
echo "ok: a bisection from S6_PREVIOUS alone makes the rest shape first"
# The grid runs that an earlier report covers are not run again: the report is made from its rows.
# (the rows were made by version "v", so only with S6_PREVIOUS_ANY_VERSION=1: by default an earlier
# row counts only when this version made it, test_s6's Report.test_earlier_rows_of_another_version_*)
make -C "$src/pipelines" s6-smoke BUILD="$build" RESULTS="$work" S6_PRESSURES=350 S6_DIAMETERS="8.4 2.8" S6_BISECT=0 \
     S6_PREVIOUS="$work/previous.csv" S6_PREVIOUS_ANY_VERSION=1 > "$work/make0.log" 2>&1 || { tail -n 40 "$work/make0.log"; exit 1; }
[[ ! -e $work/s6-smoke/p_350 ]] || { echo "FAIL: a run covered by S6_PREVIOUS was started"; exit 1; }
[[ $(grep -c "not run, .* in $work/previous.csv" "$work/make0.log") -eq 2 ]] \
  || { echo "FAIL: not both grid runs were taken from S6_PREVIOUS"; tail -n 20 "$work/make0.log"; exit 1; }
[[ $(grep -c ",$work/previous.csv" "$work/s6-smoke/times.csv") -eq 2 ]] \
  || { echo "FAIL: times.csv does not name the earlier report as the rows' source"; cat "$work/s6-smoke/times.csv"; exit 1; }
echo "ok: the grid runs covered by S6_PREVIOUS were not run; the report names their source"
rm -rf "$work/s6-smoke"
make "${args[@]}" > "$work/make.log" 2>&1 || { tail -n 40 "$work/make.log"; exit 1; }
study=$work/s6-smoke
for f in times.csv critical_diameter.csv critical_diameter.md s6_times.png s6_map.png; do
  [[ -s $study/$f ]] || { echo "FAIL: no $f"; exit 1; }
done
cat "$study/times.csv" "$study/critical_diameter.csv"
/usr/bin/python3 - "$study" <<'PY'
import csv, sys
study = sys.argv[1]
rows = {r["d_c_um"]: r for r in csv.DictReader(open(f"{study}/times.csv"))}
assert set(rows) == {"8.4", "2.8"}, rows
assert rows["8.4"]["outcome"] == "passed" and 0.1 < float(rows["8.4"]["t_outlet_ms"]) < 0.314, rows["8.4"]
assert rows["2.8"]["outcome"] in ("blocked", "not passed by T_max"), rows["2.8"]
assert all(float(r["wall_s"]) > 0 for r in rows.values()), rows
# each run's largest area of its leading cell and the passage limit at it, from its cells.h5
assert all(0.98 < float(r["max_area_ratio"]) < 1.2 and 2.0 < float(r["passage_limit_dilated_um"]) < 2.8
           for r in rows.values()), rows
# each run's thinnest plasma film between a membrane and the wall (cells.h5 wall_gap): no node in the wall
assert all(0 < float(r["min_wall_gap_um"]) < 3 for r in rows.values()), rows
import tomllib
for d in ("8.4", "2.8"):  # each run's resolved scene: its diameter, and the background pressure p_in
    sc = tomllib.load(open(f"{study}/p_350/d_{d}/scene.toml", "rb"))
    assert abs(sc["capillary"]["constriction_diameter"] - float(d)) < 1e-9, sc["capillary"]
    assert sc["sph"]["background_pressure"] == 350.0, sc["sph"]
(c,) = list(csv.DictReader(open(f"{study}/critical_diameter.csv")))
assert (c["bracket_lo_um"], c["bracket_hi_um"]) == ("2.8", "8.4"), c
assert c["d_star_fit_um"] == "" and "too few" in c["note"], c
print("ok: 8.4 um passed at", rows["8.4"]["t_outlet_ms"], "ms; 2.8 um", rows["2.8"]["outcome"])
PY
before=$(cat "$study"/p_350/d_*/wall_seconds | wc -l)
make "${args[@]}" > "$work/make2.log" 2>&1 || { tail -n 40 "$work/make2.log"; exit 1; }
after=$(cat "$study"/p_350/d_*/wall_seconds | wc -l)
[[ $before -eq $after ]] || { echo "FAIL: the second make ran a run again"; exit 1; }
echo "ok: the second make ran nothing again"
