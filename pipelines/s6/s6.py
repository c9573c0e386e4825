#!/usr/bin/python3
"""S6, the critical stenosis diameter: one run per (p_in, d_c), bisection on d_c, fit, report.

  s6.py run     RUN-OPTIONS --pressure P --diameter D   one run through the launcher
  s6.py bisect  RUN-OPTIONS --pressures "P ..." --tol T per pressure, bisect d_c between the
                                                        largest non-passing and the smallest
                                                        passing diameter of the runs so far
  s6.py report  --study DIR --pressures "P ..."         times.csv, critical_diameter.csv/.md,
                                                        s6_times.png, s6_map.png

A run lives in STUDY/p_<P>/d_<D>/ (flowsolver's outputs, `done`, `wall_seconds`). Outcomes:
"passed" (the 1st RBC's centre reached the outlet; its outlet time), "blocked" (the blocked
test of cells.blocked_*), "not passed by T_max" (the time cap came first), "unstable" (the run
went unstable: not counted on either side), "missing" (not run or not finished).
For bisection and the map, "blocked" and "not passed by T_max" are both "not passed".
"""
import argparse
import concurrent.futures
import csv
import math
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py, canon.py
import canon  # noqa: E402
import runs  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))  # pipelines/s6
ROOT = os.path.dirname(os.path.dirname(HERE))  # the repository
SCRIPTS = os.path.join(ROOT, "scripts")  # the shared helpers: launch_run.sh, flow_run.sh
NOT_PASSED = ("blocked", "not passed by T_max")
HERE_RUN = "run directory"  # times.csv's source of a row read from this study's run directory


fmt = canon.fmt  # (p, d_c) as a run directory names them: the one normalisation


def run_dir(study, p, d):
    return os.path.join(study, f"p_{fmt(p)}", f"d_{fmt(d)}")


# ---------------------------------------------------------------------------------------------
# running


def corner_radius(d_c, d_i, fixed):
    """The S6 default R = d_i - d_c (twice the constriction's radial depth), or a fixed R."""
    return fixed if fixed is not None else d_i - d_c


def time_cap(p, tmax_at_1000):
    """T_max scales with 1 / p_in: the cells' speed scales with the pressure gradient."""
    return tmax_at_1000 * 1000.0 / p


def background_pressure(p, fixed):
    """sph.background_pressure of a run: p_in unless fixed. With 0 the fluid downstream of the
    stenosis sits at negative pressure in the start-up transient (down to -530 Pa at 1000 Pa,
    d_c 2.8 um), and SPH's tensile instability grows an axial jet there: the quick runs at 1000 Pa
    through 2.8 and 4.4 um went unstable at 0.047 ms (README, S6). The transient scales with
    p_in, so p_b = p_in keeps every pressure positive."""
    return fixed if fixed is not None else p


def flow_command(a, p, d):
    """The flow_run.sh command line of one run (through launch_run.sh)."""
    out = run_dir(a.study, p, d)
    sets = {
        "capillary.constriction_diameter": fmt(d),
        "capillary.corner_radius": fmt(corner_radius(d, a.inlet_diameter, a.corner_radius)),
        "drive.inlet_pressure": fmt(p),
        "sph.background_pressure": fmt(background_pressure(p, a.background_pressure)),
        "run.end_time": f"{time_cap(p, a.tmax):.6g}",
    }
    cmd = [os.path.join(SCRIPTS, "launch_run.sh"), out, os.path.join(SCRIPTS, "flow_run.sh"), a.solver, out, a.scene,
           a.membrane]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    for extra in a.set or []:
        cmd += ["--set", extra]
    return out, cmd


def run_one(a, p, d):
    """One run (skipped when it is done already); True when it finished."""
    out, cmd = flow_command(a, p, d)
    if os.path.exists(os.path.join(out, "done")):
        return True
    os.makedirs(out, exist_ok=True)
    print(f"s6: run p_in {fmt(p)} Pa, d_c {fmt(d)} um -> {out}", flush=True)
    env = dict(os.environ, FLOW_RUN_ACCEPT_UNSTABLE="1")
    with open(os.path.join(out, "launch.log"), "a") as log:
        rc = subprocess.call(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        print(f"s6: run {out} failed (exit {rc}); see {out}/launch.log", file=sys.stderr, flush=True)
    return rc == 0


# ---------------------------------------------------------------------------------------------
# reading runs


def text(v):
    """An HDF5 string attribute (flowsolver writes fixed-length strings: bytes in h5py)."""
    return v.decode() if isinstance(v, bytes) else str(v)


def scene_numbers(out):
    """(sph.background_pressure in Pa, run.end_time in ms) of the run's resolved scene.toml,
    NaN without one; the time cap only draws the plot, so a scene without it gives NaN."""
    if not os.path.exists(os.path.join(out, "scene.toml")):
        return float("nan"), float("nan")
    sc = runs.scene(out, "s6")
    t_max = runs.scene_value(sc, "run.end_time", out, "s6") if "end_time" in sc.get("run", {}) else float("nan")
    return runs.scene_value(sc, "sph.background_pressure", out, "s6"), t_max


def passage_limit(area, volume):
    """Diameter of the narrowest spherocylinder of this area that holds this volume (the C++
    passage_limit_diameter, README "Geometric passage limit"): the root on (0, r_s] of
    2 V / r + 4/3 pi r^2 = A, the area of a capsule of radius r holding V (r_s: the sphere of V)."""
    if not (area > 0 and volume > 0):
        raise ValueError("passage_limit: area and volume must be positive")
    rs = (3 * volume / (4 * math.pi)) ** (1 / 3)
    f = lambda r: 2 * volume / r + 4 / 3 * math.pi * r * r - area  # noqa: E731 (falls on (0, rs])
    if f(rs) > 1e-12 * area:
        raise ValueError("passage_limit: area below that of a sphere of this volume")
    lo, hi = 1e-9 * rs, rs
    for _ in range(200):
        m = 0.5 * (lo + hi)
        if f(m) > 0:
            lo = m
        else:
            hi = m
    return lo + hi


def dilation(h, limit0):
    """The leading cell's largest A/A0 over the run, the V/V_rest at that sample, and the passage
    limit at that area and volume (um); A0 is the file's A0_um2 or, in files of flowsolvers
    before it was written, follows from the limit at rest, limit0, and V_rest:
    A0 = 2 V_rest / r0 + 4/3 pi r0^2. NaNs where the run's cells.h5 lacks what this needs."""
    nan = (float("nan"),) * 3
    try:
        cells = h["cells"]
        lead = np.asarray(cells["cell"]) == 1
        ratio = np.asarray(cells["area_ratio"])[lead]
        vol = np.asarray(cells["V_over_Vrest"])[lead]
        v_rest = float(h.attrs["V_rest_um3"])
    except KeyError:
        return nan
    if ratio.size == 0 or not (limit0 > 0) or not np.isfinite(ratio).all():
        return nan
    k = int(np.argmax(ratio))
    r0 = 0.5 * limit0
    a0 = float(h.attrs["A0_um2"]) if "A0_um2" in h.attrs else 2 * v_rest / r0 + 4 / 3 * math.pi * r0 * r0
    try:
        return float(ratio[k]), float(vol[k]), passage_limit(a0 * ratio[k], v_rest * vol[k])
    except ValueError:
        return nan


def wall_gap(h):
    """The thinnest plasma film of the run: the smallest distance of any cell's membrane nodes to
    the wall over every sample (um; cells.h5 column wall_gap). NaN where the run's cells.h5 is of
    a flowsolver before it (or its earlier rows: those are NaN and left out)."""
    try:
        g = np.asarray(h["cells"]["wall_gap"], dtype=float)
    except KeyError:
        return float("nan")
    g = g[np.isfinite(g)]
    return float(g.min()) if g.size else float("nan")


def read_run(study, p, d):
    """A run's outcome, outlet time (ms), wall seconds, version and passage limit."""
    out = run_dir(study, p, d)
    r = {"p": float(p), "d": float(d), "dir": out, "outcome": "missing", "t_outlet": float("nan"),
         "wall_s": float("nan"), "version": "", "limit": float("nan"), "p_b": float("nan"), "t_max": float("nan"),
         "source": "", "max_area": float("nan"), "limit_dilated": float("nan"), "wall_gap": float("nan")}
    done = os.path.join(out, "done")
    if not os.path.exists(done):
        return r
    r["p_b"], r["t_max"] = scene_numbers(out)
    walls = []
    if os.path.exists(os.path.join(out, "wall_seconds")):
        with open(os.path.join(out, "wall_seconds")) as f:
            for line in f:
                fields = line.split()
                if fields:
                    walls.append(float(fields[0]))
    r["wall_s"] = sum(walls) if walls else float("nan")
    import h5py
    path = os.path.join(out, "cells.h5")
    with open(done) as f:
        if f.read().strip() == "unstable":
            r["outcome"] = "unstable"
            try:  # the version that made it, where its cells.h5 was written before it stopped
                if os.path.exists(path) and runs.h5_problem(path) is None:
                    with h5py.File(path, "r") as h:
                        r["version"] = text(h.attrs.get("version", ""))
            except (OSError, RuntimeError, ValueError, KeyError, TypeError, UnicodeDecodeError):
                pass
            return r
    try:
        problem = runs.h5_problem(path) if os.path.exists(path) else None
        if problem is not None:  # corrupted: h5py raises RuntimeError / ValueError, libhdf5 may crash
            raise OSError(problem)
        with h5py.File(path, "r") as h:
            ev = h["events"]
            r["outcome"] = text(ev.attrs["outcome"])
            t = float(ev["t_outlet"][0])
            r["t_outlet"] = t if t >= 0 else float("nan")
            r["version"] = text(h.attrs.get("version", ""))
            if "passage_limit_diameter_um" in ev.attrs:
                r["limit"] = float(ev.attrs["passage_limit_diameter_um"])
                r["max_area"], _, r["limit_dilated"] = dilation(h, r["limit"])
            r["wall_gap"] = wall_gap(h)
    except (OSError, KeyError, RuntimeError, ValueError, TypeError, IndexError, UnicodeDecodeError) as e:
        raise SystemExit(f"s6: {path}: cannot read the run's events ({runs.one_line(e)}); remove {done} to run it "
                         "again")
    if r["outcome"] == "passed" and not r["t_outlet"] >= 0:
        raise SystemExit(f"s6: {path}: dataset events/t_outlet: a passed run without an outlet time "
                         f"({t!r}); remove {done} to run it again")
    if r["outcome"] not in ("passed",) + NOT_PASSED:
        raise SystemExit(f"s6: {path}: unexpected outcome '{r['outcome']}' in a finished run")
    return r


def runs_at(study, p, previous=None):
    """Every run directory at pressure p, by diameter; with `previous` (read_previous), also the
    earlier report's rows at p whose run directory here has not finished (a study directory
    whose raw outputs are gone: a wiped scratch disk, another machine)."""
    base = os.path.join(study, f"p_{fmt(p)}")
    names = {}
    if os.path.isdir(base):
        for name in sorted(os.listdir(base)):
            if name.startswith("d_"):
                try:
                    d = float(name[2:])
                except ValueError:
                    continue
                if not math.isfinite(d) or fmt(d) != name[2:]:
                    raise SystemExit(f"s6: {os.path.join(base, name)}: not a run directory name of this study "
                                     f"(d_{fmt(d) if math.isfinite(d) else '<number>'} would be); rename or remove it")
                names[float(fmt(d))] = name
    here = {d: read_run(study, p, d) for d in names}
    for d, r in earlier_rows(previous, p).items():
        if d not in here or here[d]["outcome"] == "missing":
            here[d] = r
    return [here[d] for d in sorted(here)]


def earlier_rows(previous, p):
    """The earlier report's rows at pressure p, by diameter (read_previous keys them canonically)."""
    return {r["d"]: r for r in (previous or {}).get(float(fmt(p)), [])}


def previous_row(previous, study, p, d):
    """The earlier report's row for (p, d) where this study has no finished run there (the row
    that runs_at would count, by the same rule), else None: a grid run it covers is not run again."""
    if read_run(study, p, d)["outcome"] != "missing":
        return None
    return earlier_rows(previous, p).get(float(fmt(d)))


PREVIOUS_COLUMNS = ["p_in_Pa", "d_c_um", "outcome", "t_outlet_ms", "wall_s", "version", "background_pressure_Pa",
                    "t_max_ms"]
OUTCOMES = ("passed",) + NOT_PASSED + ("unstable", "missing")


def read_previous(path):
    """The rows of an earlier report's times.csv, {p_in: [run rows]}, for the runs whose
    directories are not here (s6.py report/bisect --previous). The file is untrusted: a wrong
    header, a number that does not parse, an unknown outcome or a passed run without an outlet
    time is an error naming the file, the line and the column. Rows marked missing are left out.
    Each row keeps where it came from (`source`: the file, or the source the file recorded)."""
    def bad(line, col, want, got):
        raise SystemExit(f"s6: {path} line {line}: column {col}: expected {want}, got '{got}'")

    try:
        with open(path, newline="") as f:
            table = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise SystemExit(f"s6: {path}: cannot read the earlier report ({e})")
    if not table or table[0][:len(PREVIOUS_COLUMNS)] != PREVIOUS_COLUMNS:
        raise SystemExit(f"s6: {path} line 1: expected the times.csv header "
                         f"{','.join(PREVIOUS_COLUMNS)}[,max_area_ratio,passage_limit_dilated_um][,min_wall_gap_um][,source], got '{','.join(table[0]) if table else ''}'")
    header = table[0]
    # a file in the repository (pipelines/s6/results/*/times.csv) is named from its root
    shown = os.path.relpath(os.path.abspath(path), ROOT)
    if shown.startswith(".."):
        shown = os.path.abspath(path)
    out = {}
    for n, fields in enumerate(table[1:], start=2):
        if not fields:
            continue
        if len(fields) != len(header):
            raise SystemExit(f"s6: {path} line {n}: expected {len(header)} columns, got {len(fields)}")
        row = dict(zip(header, fields))

        def num(col, required, signed=False):
            v = row[col].strip()
            if not v and not required:
                return float("nan")
            try:
                x = float(v)
            except ValueError:
                x = float("nan")
            if not math.isfinite(x) or (x < 0 and not signed) or (required and x == 0):
                bad(n, col, "a finite positive number" if required else
                    "empty or a finite number" + ("" if signed else " >= 0"), v)
            return x

        outcome = row["outcome"].strip()
        if outcome not in OUTCOMES:
            bad(n, "outcome", " or ".join(OUTCOMES), outcome)
        if outcome == "missing":
            continue
        r = {"p": num("p_in_Pa", True), "d": num("d_c_um", True), "outcome": outcome,
             "t_outlet": num("t_outlet_ms", outcome == "passed"), "wall_s": num("wall_s", False),
             "version": row["version"].strip(), "limit": float("nan"), "p_b": num("background_pressure_Pa", False),
             "t_max": num("t_max_ms", False), "source": row.get("source", "").strip(),
             "max_area": num("max_area_ratio", False) if "max_area_ratio" in row else float("nan"),
             "limit_dilated": (num("passage_limit_dilated_um", False) if "passage_limit_dilated_um" in row
                               else float("nan")),
             "wall_gap": num("min_wall_gap_um", False, signed=True) if "min_wall_gap_um" in row else float("nan")}
        if r["source"] in ("", HERE_RUN):
            r["source"] = shown

        r["dir"] = r["source"]
        if outcome != "passed":
            r["t_outlet"] = float("nan")
        # one normalisation of (p, d_c) for every comparison: 3.8 and 3.8001 are one run directory
        key = float(fmt(r["p"]))
        r["p"], r["d"] = key, float(fmt(r["d"]))
        r["line"] = n
        for q in out.get(key, []):
            if q["d"] == r["d"]:
                raise SystemExit(f"s6: {path}:{n}: p_in {fmt(r['p'])} Pa, d_c {fmt(r['d'])} um again "
                                 f"(line {q['line']} has it: the same run directory); one row per run")
        out.setdefault(key, []).append(r)
    return out


def same_version(previous, version, any_version, path):
    """The earlier report's rows that this program version may count (one version per table:
    #33): those made by `version`, or every row with `any_version` (S6_PREVIOUS_ANY_VERSION=1).
    The rows left out are named in one line on stdout."""
    if previous is None or any_version:
        return previous
    kept, dropped = {}, []
    for p, rows in previous.items():
        for r in rows:
            (kept.setdefault(p, []) if version and r["version"] == version else dropped).append(r)
    if dropped:
        others = sorted({r["version"] or "no version" for r in dropped})
        print(f"s6: {path}: {len(dropped)} earlier row{'s' if len(dropped) != 1 else ''} left out: made by "
              f"{', '.join(others)}, not {version or 'one version of this study'} "
              "(S6_PREVIOUS_ANY_VERSION=1 counts them; the table is then mixed)", flush=True)
    return kept


def solver_version(solver):
    """The version line of a flowsolver binary (as its outputs record it)."""
    try:
        out = subprocess.run([solver, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise SystemExit(f"s6: {solver}: cannot run it for its version ({e})")
    line = out.stdout.strip().splitlines()[0] if out.stdout.strip() else ""
    if out.returncode != 0 or not line:
        raise SystemExit(f"s6: {solver} --version: exit {out.returncode}, no version line")
    return line


def study_version(study, pressures):
    """The one version that made this study's own finished runs at these pressures, or None."""
    versions = {r["version"] for p in pressures for r in runs_at(study, p) if r["outcome"] != "missing"}
    return versions.pop() if len(versions) == 1 else None


# ---------------------------------------------------------------------------------------------
# bisection


def bracket(results):
    """(lo, hi) from {d: passed?}: lo the largest non-passing diameter below the smallest passing
    one, hi the smallest passing diameter above lo. None where a side has no run."""
    passed = sorted(d for d, ok in results.items() if ok)
    if not passed:
        return (max(results) if results else None), None
    below = [d for d, ok in results.items() if not ok and d < passed[0]]
    lo = max(below) if below else None
    hi = min(d for d in passed if lo is None or d > lo)
    return lo, hi


def midpoint(lo, hi, tol, resolution=0.01):
    """The bisection's next diameter in (lo, hi), rounded to `resolution`; None where the
    interval is within tol or the midpoint rounds onto an end."""
    if lo is None or hi is None or hi - lo <= tol + 1e-9:
        return None
    mid = float(fmt(round(0.5 * (lo + hi) / resolution) * resolution))  # 3.8, not 3.8000000000000003
    return None if mid <= lo + 1e-9 or mid >= hi - 1e-9 else mid


def tree_points(lo, hi, tol, levels, resolution=0.01):
    """The midpoints of the next `levels` levels of bisection from (lo, hi): the one the next
    step needs, the two the step after might need, ... (2^levels - 1 at most)."""
    pts, frontier = [], [(lo, hi)]
    for _ in range(levels):
        nxt = []
        for l, h in frontier:
            mid = midpoint(l, h, tol, resolution)
            if mid is not None:
                pts.append(mid)
                nxt += [(l, mid), (mid, h)]
        frontier = nxt
    return pts


def bisect_waves(results, run_many, tol, levels=1, resolution=0.01, undecided=()):
    """Bisect d_c in place: results {d: passed?} from the runs so far. Each wave runs, at once,
    every midpoint of the next `levels` levels that has no result yet (run_many(ds) -> {d:
    passed? or None}); levels = 1 is the plain one-run-at-a-time bisection. The bracket after
    each wave is that of all results: where the runs are monotone in d_c it is the plain
    bisection's, reached in ceil(steps / levels) waves.
    A midpoint whose run is undecided (unstable or failed) is stepped around once: the
    midpoints of its two halves are run instead (levels = 1: the upper one first, the lower one
    only if the upper did not move the bracket; levels > 1: both halves' next levels - 1 levels
    in one wave), so one unstable diameter costs the bisection one or two runs, not its end.
    Stops when hi - lo <= tol, the midpoint rounds onto an end, or the midpoint is undecided
    and so are (or no interval is left for) its halves' midpoints. `undecided`: diameters whose
    finished runs decided nothing (an unstable run of this study or an earlier report's), not
    run again. Returns (lo, hi, new decided runs)."""
    steps = 0
    undecided = {float(fmt(d)) for d in undecided}
    while True:
        lo, hi = bracket(results)
        mid = midpoint(lo, hi, tol, resolution)
        if mid is None:
            return lo, hi, steps
        if mid in undecided:
            sub = max(1, levels - 1)
            around = tree_points(mid, hi, tol, sub, resolution) + tree_points(lo, mid, tol, sub, resolution)
            todo = [d for d in around if d not in results and d not in undecided]
            if levels <= 1:
                todo = todo[:1]
        else:
            todo = [d for d in tree_points(lo, hi, tol, max(1, levels), resolution)
                    if d not in results and d not in undecided]
        if not todo:
            return lo, hi, steps
        for d, ok in run_many(todo).items():
            if ok is None:
                undecided.add(d)
            else:
                results[d] = ok
                steps += 1


def bisect(results, run, tol, resolution=0.01):
    """The plain bisection: one run per step, run(d) -> passed? (None: undecided)."""
    return bisect_waves(results, lambda ds: {d: run(d) for d in ds}, tol, 1, resolution)


def expected_steps(lo, hi, tol):
    return max(0, math.ceil(math.log2((hi - lo) / tol) - 1e-9)) if hi - lo > tol + 1e-9 else 0


def decided(r):
    """passed? for bisection: True passed, False not passed, None undecided (unstable/missing)."""
    if r["outcome"] == "passed":
        return True
    if r["outcome"] in NOT_PASSED:
        return False
    return None


def bisect_pressure(a, p, previous=None):
    results, undecided = {}, []
    for r in runs_at(a.study, p, previous):
        ok = decided(r)
        if ok is not None:
            results[r["d"]] = ok
        elif r["outcome"] != "missing":
            undecided.append(r["d"])

    def run(d):
        if not run_one(a, p, d):
            return None
        return decided(read_run(a.study, p, d))

    def run_many(ds):
        new = [d for d in ds if not os.path.exists(os.path.join(run_dir(a.study, p, d), "done"))]
        if len(new) > 1:
            print(f"s6: p_in {fmt(p)} Pa: {len(new)} bisection runs at once (d_c {', '.join(fmt(d) for d in new)} um)",
                  flush=True)
        with concurrent.futures.ThreadPoolExecutor(max_workers=len(ds)) as ex:
            return dict(zip(ds, ex.map(run, ds)))

    lo, hi, steps = bisect_waves(results, run_many, a.tol, a.levels, undecided=undecided)
    print(f"s6: p_in {fmt(p)} Pa: bracket ({lo}, {hi}) um after {steps} bisection runs", flush=True)
    return steps


# ---------------------------------------------------------------------------------------------
# fit


def divergent(d, t_inf, a, d_star, b):
    return t_inf + a / np.power(np.maximum(d - d_star, 1e-12), b)


def fit_critical(d, t, fixed_b=1.0):
    """Fit t = t_inf + a / (d - d*)^b to passed points, b fixed (default 1) or free (None).
    Returns a dict, or None with too few points (4 with b fixed, 5 with b free).
    Uncertainty of d*: the fit covariance (1 sigma) and the largest leave-one-out change.
    b free is poorly conditioned on an 8-point grid: on synthetic data with 1 % noise it misses
    d* by 5 % (median) and up to 25 %, against 0.5 % and 1.6 % with b fixed at its true value
    (tests/python/test_s6.py); so b is fixed by default and the bisection bracket is the
    model-free answer."""
    from scipy.optimize import curve_fit
    d = np.asarray(d, float)
    t = np.asarray(t, float)
    n = len(d)
    free_b = fixed_b is None
    if n < (5 if free_b else 4):
        return None
    b0 = 1.0 if fixed_b is None else fixed_b
    dmin = d.min()

    def one(dd, tt):
        span = dd.max() - dd.min()
        best = None
        for frac in (0.2, 0.5, 0.8, 0.95):  # starting guesses for d*, below the smallest point
            ds0 = dd.min() - frac * max(span, 1.0)
            a0 = max((tt.max() - tt.min()) * (dd.min() - ds0) ** b0, 1e-6)
            p0 = [max(tt.min() * 0.8, 0.0), a0, ds0] + ([b0] if free_b else [])
            lower = [-np.inf, 0.0, 0.0] + ([0.2] if free_b else [])
            upper = [np.inf, np.inf, dd.min() - 1e-3] + ([6.0] if free_b else [])
            f = (lambda x, ti, aa, ds, bb: divergent(x, ti, aa, ds, bb)) if free_b else \
                (lambda x, ti, aa, ds: divergent(x, ti, aa, ds, b0))
            try:
                popt, pcov = curve_fit(f, dd, tt, p0=p0, bounds=(lower, upper), maxfev=20000)
            except (RuntimeError, ValueError):
                continue
            res = float(np.sum((f(dd, *popt) - tt) ** 2))
            if best is None or res < best[2]:
                best = (popt, pcov, res)
        return best

    best = one(d, t)
    if best is None:
        return None
    popt, pcov, res = best
    sigma = float(np.sqrt(pcov[2, 2])) if np.all(np.isfinite(pcov)) else float("nan")
    loo = []
    if n - 1 >= (5 if free_b else 4):
        for k in range(n):
            m = np.arange(n) != k
            o = one(d[m], t[m])
            if o is not None:
                loo.append(abs(o[0][2] - popt[2]))
    return {"t_inf": float(popt[0]), "a": float(popt[1]), "d_star": float(popt[2]),
            "b": float(popt[3]) if free_b else b0, "b_free": free_b, "sigma_fit": sigma,
            "loo": max(loo) if loo else float("nan"), "n": n, "rms": math.sqrt(res / n), "d_min": float(dmin)}


# ---------------------------------------------------------------------------------------------
# report


def pressure_scaling(rows):
    """Outlet times scaled by the pressure, t_outlet * p_in / p_ref (p_ref the highest pressure
    with a passed run at that diameter), for every diameter passed at two or more pressures:
    [(d_c, p_ref, {p_in: scaled time})]. A Stokes flow of cells that deform alike gives equal
    scaled times; the membrane's elastic response (the capillary number, viscous stress over
    membrane stiffness, scales with p_in) makes them differ."""
    by_d = {}
    for r in rows:
        if r["outcome"] == "passed" and not math.isnan(r["t_outlet"]):
            by_d.setdefault(r["d"], {})[r["p"]] = r["t_outlet"]
    out = []
    for d in sorted(by_d, reverse=True):
        times = by_d[d]
        if len(times) < 2:
            continue
        p_ref = max(times)
        out.append((d, p_ref, {p: t * p / p_ref for p, t in sorted(times.items(), reverse=True)}))
    return out


def fnum(x, spec=".3f"):
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def provenance(rows):
    """None when one committed program version made every row; else why the table is not a
    result (MODEL.md: a published result is made by one committed version)."""
    versions = sorted({r["version"] for r in rows if r["version"]})
    unknown = sum(1 for r in rows if r["outcome"] != "missing" and not r["version"])
    why = []
    if len(versions) > 1:
        why.append(f"{len(versions)} program versions made its rows")
    dirty = [v for v in versions if "-dirty" in v]
    if dirty:
        why.append(f"{len(dirty)} of them an uncommitted tree (-dirty)" if len(versions) > 1 else
                   "an uncommitted tree (-dirty) made it")
    if unknown:
        why.append(f"{unknown} row{'s' if unknown != 1 else ''} record{'' if unknown != 1 else 's'} no version")
    return "; ".join(why) or None


def report(study, pressures, tol, preset, fit_b=1.0, previous=None):
    rows, summary = [], []
    for p in pressures:
        runs = runs_at(study, p, previous)
        rows += runs
        passed = [r for r in runs if r["outcome"] == "passed"]
        results = {r["d"]: decided(r) for r in runs if decided(r) is not None}
        lo, hi = bracket(results)
        fit = fit_critical([r["d"] for r in passed], [r["t_outlet"] for r in passed], fit_b)
        if not runs:
            note = "no runs"
        elif not passed:
            note = "no diameter passed: d* above the largest run"
        elif fit is None:
            note = f"{len(passed)} passed point{'s' if len(passed) != 1 else ''}: too few to fit ({5 if fit_b is None else 4} needed)"
        else:
            note = f"fit to {fit['n']} passed points, b " + ("free" if fit["b_free"] else f"fixed at {fit_b:g}")
        if lo is None and passed:
            note += f"; nothing run below the smallest passed diameter ({fmt(min(r['d'] for r in passed))} um) was not passed: d* lies below it"
        inside = [r for r in runs if decided(r) is None and r["outcome"] != "missing" and lo is not None
                  and hi is not None and lo < r["d"] < hi]
        if inside:
            note += "; inside the bracket: " + ", ".join(f"{fmt(r['d'])} um {r['outcome']}" for r in inside)
        done = [r for r in runs if r["outcome"] != "missing"]
        if len(done) < len(runs):
            note += f"; {len(runs) - len(done)} run(s) not finished"
        summary.append({"p": p, "fit": fit, "lo": lo, "hi": hi, "runs": len(done), "note": note,
                        "wall": sum(r["wall_s"] for r in runs if not math.isnan(r["wall_s"]))})
    versions = sorted({r["version"] for r in rows if r["version"]})
    limits = [r["limit"] for r in rows if not math.isnan(r["limit"])]
    limit = limits[0] if limits else float("nan")

    # the run whose leading cell stretched most: its area and the passage limit there (the .md, the plots)
    dil = [r for r in rows if not math.isnan(r["limit_dilated"])]
    top = max(dil, key=lambda r: r["max_area"]) if dil else None

    os.makedirs(study, exist_ok=True)
    with open(os.path.join(study, "times.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(PREVIOUS_COLUMNS + ["max_area_ratio", "passage_limit_dilated_um", "min_wall_gap_um", "source"])
        for r in rows:
            w.writerow([fmt(r["p"]), fmt(r["d"]), r["outcome"], fnum(r["t_outlet"], ".6g"), fnum(r["wall_s"], ".1f"),
                        r["version"], fnum(r["p_b"], "g"), fnum(r["t_max"], ".6g"), fnum(r["max_area"], ".4f"),
                        fnum(r["limit_dilated"], ".3f"), fnum(r["wall_gap"], ".3f"), r["source"] or HERE_RUN])
    cols = ["p_in_Pa", "d_star_fit_um", "d_star_sigma_fit_um", "d_star_loo_um", "t_inf_ms", "a", "b",
            "bracket_lo_um", "bracket_hi_um", "runs", "wall_s", "note"]
    with open(os.path.join(study, "critical_diameter.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for s in summary:
            fit = s["fit"] or {}
            w.writerow([fmt(s["p"]), fnum(fit.get("d_star")), fnum(fit.get("sigma_fit")), fnum(fit.get("loo")),
                        fnum(fit.get("t_inf"), ".4g"), fnum(fit.get("a"), ".4g"), fnum(fit.get("b"), ".3g"),
                        fnum(s["lo"], "g"), fnum(s["hi"], "g"), s["runs"], fnum(s["wall"], ".0f"), s["note"]])
    warning = provenance(rows)
    with open(os.path.join(study, "critical_diameter.md"), "w") as f:
        f.write(f"# S6 critical stenosis diameter ({preset} preset)\n\n")
        if warning:
            f.write(f"**Not a result: {warning}.** A published table is made by one committed version: "
                    "rerun the other rows with it (the versions are listed below and in times.csv).\n\n")
        f.write("Fit: t = t_inf + a / (d_c - d*)^b (b: see note) to the passed runs' outlet times (± 1 sigma of the fit; "
                "loo: the largest change of d* when one point is left out). Bisection: d* lies between "
                f"the largest diameter not passed and the smallest passed (tolerance {tol} um). "
                f"Geometric limit of this cell (narrowest cylinder holding its area and volume): "
                f"{fnum(limit)} um")
        if top:
            f.write(f"; at the largest area the leading cell reached in these runs, A/A0 {top['max_area']:.4f} "
                    f"({fmt(top['p'])} Pa, d_c {fmt(top['d'])} um), {top['limit_dilated']:.3f} um "
                    "(times.csv: each run's largest A/A0 of its leading cell and the limit at that area and "
                    "volume; the membrane's area terms let it stretch)")
        gaps = [r for r in rows if not math.isnan(r["wall_gap"])]
        if gaps:
            g = min(gaps, key=lambda r: r["wall_gap"])
            f.write(f"; the thinnest plasma film between a membrane and the wall in these runs, "
                    f"{g['wall_gap']:.3f} um ({fmt(g['p'])} Pa, d_c {fmt(g['d'])} um; times.csv min_wall_gap_um: "
                    "each run's smallest distance of a membrane node to the wall, over every cell and sample)")
        f.write(".\n\n")
        f.write("| p_in (Pa) | d* fit (um) | ± fit | loo | b | bracket (um) | runs | wall (h) | note |\n")
        f.write("|---|---|---|---|---|---|---|---|---|\n")
        for s in summary:
            fit = s["fit"] or {}
            br = f"{fnum(s['lo'], 'g') or '-'} – {fnum(s['hi'], 'g') or '-'}"
            f.write(f"| {fmt(s['p'])} | {fnum(fit.get('d_star')) or '-'} | {fnum(fit.get('sigma_fit')) or '-'} | "
                    f"{fnum(fit.get('loo')) or '-'} | {fnum(fit.get('b'), '.2f') or '-'} | {br} | {s['runs']} | "
                    f"{s['wall'] / 3600:.2f} | {s['note']} |\n")
        f.write(f"\nRuns made by: {', '.join(versions) or 'unknown'}")
        if len(versions) > 1:
            f.write(" (**more than one version**: the runs were not all made by the same program)")
        pbs = sorted({(r["p"], r["p_b"]) for r in rows if not math.isnan(r["p_b"])})
        if pbs:
            f.write(". Background pressure (sph.background_pressure): " +
                    ", ".join(f"{fmt(pb)} Pa at {fmt(p)} Pa" for p, pb in pbs))
        carried = [r for r in rows if r["source"]]
        if carried:
            f.write(f". {len(carried)} of the {len(rows)} rows are an earlier report's "
                    f"({', '.join(sorted({r['source'] for r in carried}))}: their run directories are not in this "
                    "study; times.csv's source column says which)")
        f.write(f". Every run: times.csv. Total wall time {sum(s['wall'] for s in summary) / 3600:.2f} h.\n")
        scaled = pressure_scaling(rows)
        if scaled:
            ps = sorted({p for _, _, t in scaled for p in t}, reverse=True)
            f.write("\n## Outlet time scaled by the pressure\n\n"
                    "t_outlet × p_in / p_ref (ms), p_ref the highest pressure passed at that diameter, and its ratio "
                    "to p_ref's time: 1 if the cells' motion scaled as a Stokes flow (speed ∝ p_in); above 1: slower at "
                    "the lower pressure than that scaling, the membrane's stiffness weighing more against the smaller "
                    "viscous stresses (the capillary number scales with p_in).\n\n")
            f.write("| d_c (um) | " + " | ".join(f"{fmt(p)} Pa" for p in ps) + " | " +
                    " | ".join(f"ratio {fmt(p)} Pa" for p in ps[1:]) + " |\n")
            f.write("|---" * (1 + 2 * len(ps) - 1) + "|\n")
            for d, p_ref, t in scaled:
                cells = [fnum(t.get(p), ".4f") or "-" for p in ps]
                ratios = [fnum(t[p] / t[p_ref], ".3f") if p in t else "-" for p in ps[1:]]
                f.write(f"| {fmt(d)} | " + " | ".join(cells) + " | " + " | ".join(ratios) + " |\n")
    plot(study, rows, summary, limit, versions, preset, top, warning)
    print(f"s6: report in {study}: times.csv, critical_diameter.csv/.md, s6_times.png, s6_map.png")


def plot(study, rows, summary, limit, versions, preset, top=None, warning=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    foot = f"flowsolver {versions[0] if len(versions) == 1 else ' / '.join(versions) or '?'}; {preset} preset"
    dilated = (top["max_area"], top["limit_dilated"]) if top else None
    fig, ax = plt.subplots(figsize=(7, 4.5))
    top = 0.0
    for k, s in enumerate(summary):
        c = f"C{k}"
        pts = sorted((r["d"], r["t_outlet"]) for r in rows if r["p"] == s["p"] and r["outcome"] == "passed")
        if pts:
            ax.plot([x for x, _ in pts], [y for _, y in pts], "o", color=c, label=f"{fmt(s['p'])} Pa")
        # the runs not passed, at their time cap (their outlet time is beyond it)
        capped = sorted((r["d"], r["t_max"]) for r in rows
                        if r["p"] == s["p"] and r["outcome"] in NOT_PASSED and not math.isnan(r["t_max"]))
        if capped:
            ax.plot([x for x, _ in capped], [y for _, y in capped], "^", color=c, mfc="none",
                    label=f"{fmt(s['p'])} Pa: not passed, at T_max")
            top = max(top, max(y for _, y in capped))
        if pts:
            top = max(top, max(y for _, y in pts))
        fit = s["fit"]
        if fit:
            x = np.linspace(fit["d_star"] + 0.02 * (9 - fit["d_star"]), max(x for x, _ in pts), 200)
            ax.plot(x, divergent(x, fit["t_inf"], fit["a"], fit["d_star"], fit["b"]), "-", color=c, lw=1)
            ax.axvline(fit["d_star"], color=c, ls=":", lw=1)
    if top > 0:
        ax.set_ylim(0, 2.0 * top)  # the fitted curves diverge: show the runs' range
    finish(plt, fig, ax, limit, "outlet time of the 1st RBC (ms)",
           "S6: outlet time against stenosis diameter (dotted: fitted d*)", foot, os.path.join(study, "s6_times.png"),
           dilated, warning)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    style = {"passed": ("o", "tab:green"), "blocked": ("x", "tab:red"), "not passed by T_max": ("s", "tab:orange"),
             "unstable": ("^", "tab:purple"), "missing": (".", "0.6")}
    for outcome, (m, c) in style.items():
        pts = [(r["d"], r["p"]) for r in rows if r["outcome"] == outcome]
        if pts:
            ax.scatter([x for x, _ in pts], [y for _, y in pts], marker=m, color=c, label=outcome, s=45)
    finish(plt, fig, ax, limit, "inlet pressure $p_{in}$ (Pa)", "S6: passed / blocked map", foot,
           os.path.join(study, "s6_map.png"), dilated, warning)


def finish(plt, fig, ax, limit, ylabel, title, foot, path, dilated=None, warning=None):
    """The parts both S6 plots share: the geometric limit (at rest, and at the largest area a
    leading cell reached: dilated = (A/A0, limit) or None), the d_c axis, title, legend, footnote,
    and, when the rows were not all made by one committed version, a warning across the axes."""
    if warning:
        ax.text(0.5, 0.5, f"NOT A RESULT\n{warning}", transform=ax.transAxes, ha="center", va="center",
                fontsize=11, color="tab:red", alpha=0.55, wrap=True, zorder=10)
    if not math.isnan(limit):
        ax.axvline(limit, color="k", ls="--", lw=1, label=f"geometric limit {limit:.2f} µm")
    if dilated:
        ax.axvline(dilated[1], color="0.45", ls="-.", lw=1,
                   label=f"geometric limit at A/A0 {dilated[0]:.3f}: {dilated[1]:.2f} µm")
    ax.set_xlabel("stenosis diameter $d_c$ (µm)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    # the footnote wrapped (a sweep made by several versions lists them all) below the axes
    import textwrap
    lines = textwrap.wrap(foot, 120) or [""]
    fig.text(0.01, 0.01, "\n".join(lines), fontsize=7, color="0.4", va="bottom")
    fig.tight_layout(rect=(0, 0.025 * len(lines) + 0.01, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------


def numbers(text, what):
    """A list's positive numbers in canonical form; duplicates refused (canon.numbers)."""
    return canon.numbers(text, what, "s6")


def finite(low, what):
    """An argparse type: a finite number above `low` (>= 0 when low is None), else a clear error
    (float() alone takes 'nan' and 'inf')."""
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        ok = math.isfinite(x) and (x >= 0 if low is None else x > low)
        if not ok:
            raise argparse.ArgumentTypeError(f"expected a finite number {'>= 0' if low is None else f'> {low:g}'}, "
                                             f"got '{text}'")  # argparse names the option ({what})
        return x
    return parse


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    runopts = argparse.ArgumentParser(add_help=False)
    runopts.add_argument("--study", required=True, help="study directory (results/s6-<preset>)")
    runopts.add_argument("--solver", required=True)
    runopts.add_argument("--scene", required=True)
    runopts.add_argument("--membrane", required=True)
    runopts.add_argument("--tmax", type=finite(0, "--tmax"), required=True, help="T_max at 1000 Pa (ms); scaled by 1000 / p_in")
    runopts.add_argument("--inlet-diameter", type=finite(0, "--inlet-diameter"), default=10.0, help="d_i (um), for R = d_i - d_c")
    runopts.add_argument("--corner-radius", type=finite(0, "--corner-radius"), default=None, help="a fixed R (um) instead of d_i - d_c")
    runopts.add_argument("--background-pressure", type=finite(None, "--background-pressure"), default=None,
                         help="sph.background_pressure (Pa) of every run; default p_in")
    runopts.add_argument("--set", action="append", help="a further flowsolver key=value for every run")
    r = sub.add_parser("run", parents=[runopts])
    r.add_argument("--pressure", type=finite(0, "--pressure"), required=True)
    r.add_argument("--diameter", type=finite(0, "--diameter"), required=True)
    b = sub.add_parser("bisect", parents=[runopts])
    b.add_argument("--pressures", required=True)
    b.add_argument("--tol", type=float, default=0.1)
    b.add_argument("--jobs", type=int, default=1, help="pressures bisected at once")
    b.add_argument("--levels", type=int, default=1,
                   help="bisection levels per wave: each wave runs the 2^levels - 1 midpoints of the next "
                        "levels at once (1: one run at a time)")
    rep = sub.add_parser("report")
    rep.add_argument("--study", required=True)
    rep.add_argument("--pressures", required=True)
    rep.add_argument("--tol", type=float, default=0.1)
    rep.add_argument("--preset", default="")
    rep.add_argument("--fit-b", default="1", help="the fit's exponent b, or 'free'")
    for sp in (r, b, rep):
        sp.add_argument("--previous", default="",
                        help="an earlier report's times.csv: its rows count for the runs whose directories are not here, "
                             "those made by this version (run, bisect: the solver's; report: this study's runs')")
        sp.add_argument("--previous-any-version", action="store_true",
                        help="count the earlier rows whatever version made them (the table is then mixed)")
    a = ap.parse_args(argv)
    if a.cmd == "run":
        if a.previous:
            prev = same_version(read_previous(a.previous), None if a.previous_any_version else solver_version(a.solver),
                                a.previous_any_version, a.previous)
            earlier = previous_row(prev, a.study, a.pressure, a.diameter)
            if earlier is not None:
                print(f"s6: p_in {fmt(a.pressure)} Pa, d_c {fmt(a.diameter)} um: not run, {earlier['outcome']} "
                      f"in {earlier['source']}", flush=True)
                return 0
        return 0 if run_one(a, a.pressure, a.diameter) else 1
    if a.cmd == "bisect":
        if not (a.tol > 0):
            raise SystemExit(f"s6: S6_TOL must be positive, got {a.tol}")
        if not 1 <= a.levels <= 4:
            raise SystemExit(f"s6: S6_BISECT_LEVELS must be 1 to 4 (up to 15 runs per wave), got {a.levels}")
        ps = numbers(a.pressures, "S6_PRESSURES")
        previous = read_previous(a.previous) if a.previous else None
        if previous is not None:
            previous = same_version(previous, None if a.previous_any_version else solver_version(a.solver),
                                    a.previous_any_version, a.previous)
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
            list(ex.map(lambda p: bisect_pressure(a, p, previous), ps))
        return 0
    if a.fit_b == "free":
        fit_b = None
    else:
        try:
            fit_b = float(a.fit_b)
        except ValueError:
            fit_b = -1.0
        if not (fit_b > 0) or math.isinf(fit_b):
            raise SystemExit(f"s6: S6_FIT_B must be a positive number or 'free', got '{a.fit_b}'")
    pressures = numbers(a.pressures, "S6_PRESSURES")
    previous = read_previous(a.previous) if a.previous else None
    if previous is not None:
        previous = same_version(previous, None if a.previous_any_version else study_version(a.study, pressures),
                                a.previous_any_version, a.previous)
    report(a.study, pressures, a.tol, a.preset, fit_b, previous)
    return 0


if __name__ == "__main__":
    runs.cli(main, sys.argv[1:])  # a refusal: its one line, exit 2 (as the other study scripts)
