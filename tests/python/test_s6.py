"""Tests of pipelines/s6/s6.py (issue #11): the divergent fit, the bisection, the report."""
import contextlib
import csv
import io
import math
import subprocess
import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pipelines", "s6"))
import s6  # noqa: E402

GRID = [8.4, 7.6, 6.8, 6.0, 5.2, 4.4, 3.6, 2.8]


class Fit(unittest.TestCase):
    def test_recovers_d_star_from_noisy_times(self):
        # t = 0.5 + 0.6 / (d - 3.1) ms with 1 % multiplicative noise on the grid above d*,
        # 20 noise draws: every fit within 2 % of d* (b fixed at 1, the default)
        d = np.array([x for x in GRID if x > 3.1])
        for seed in range(20):
            rng = np.random.default_rng(seed)
            t = s6.divergent(d, 0.5, 0.6, 3.1, 1.0) * (1 + 0.01 * rng.standard_normal(d.size))
            fit = s6.fit_critical(d, t)
            self.assertFalse(fit["b_free"])
            self.assertLess(abs(fit["d_star"] - 3.1) / 3.1, 0.02, (seed, fit))
            self.assertTrue(fit["sigma_fit"] > 0 and fit["loo"] >= 0, fit)
            self.assertLess(fit["d_star"], d.min())

    def test_free_exponent_on_exact_data(self):
        d = np.array([x for x in GRID if x > 3.1])
        fit = s6.fit_critical(d, s6.divergent(d, 0.5, 0.6, 3.1, 1.3), None)
        self.assertTrue(fit["b_free"])
        self.assertAlmostEqual(fit["d_star"], 3.1, delta=0.01)
        self.assertAlmostEqual(fit["b"], 1.3, delta=0.02)

    def test_exact_data_with_b_fixed(self):
        d = np.array([8.4, 7.6, 6.8, 6.0])
        t = s6.divergent(d, 0.4, 1.0, 4.5, 1.0)
        fit = s6.fit_critical(d, t)
        self.assertFalse(fit["b_free"])
        self.assertAlmostEqual(fit["d_star"], 4.5, places=3)

    def test_too_few_points(self):
        self.assertIsNone(s6.fit_critical([8.4, 7.6, 6.8], [1.0, 1.2, 1.5]))
        self.assertIsNone(s6.fit_critical([], []))
        self.assertIsNone(s6.fit_critical([8.4, 7.6, 6.8, 6.0], [1.0, 1.2, 1.5, 2.0], None))


class Bisection(unittest.TestCase):
    def test_finds_threshold_in_the_expected_number_of_steps(self):
        for threshold in (4.63, 3.01, 7.99, 5.2001):
            calls = []

            def run(d):
                calls.append(d)
                return d > threshold

            results = {d: d > threshold for d in GRID}
            lo0, hi0 = s6.bracket(results)
            lo, hi, steps = s6.bisect(results, run, 0.1)
            self.assertLessEqual(lo, threshold)
            self.assertGreater(hi, threshold)
            self.assertLessEqual(hi - lo, 0.1 + 1e-9)
            self.assertEqual(steps, len(calls))
            self.assertEqual(steps, s6.expected_steps(lo0, hi0, 0.1), (threshold, calls))

    def test_waves_give_the_same_bracket_in_fewer_waves(self):
        # levels 2 and 3: each wave runs the next levels' midpoints at once; the bracket is the
        # one-at-a-time bisection's, reached in ceil(steps / levels) waves
        for threshold in (4.63, 3.01, 7.99, 5.2001, 3.95):
            seq = {d: d > threshold for d in GRID}
            lo1, hi1, n1 = s6.bisect(seq, lambda d: d > threshold, 0.1)
            for levels in (2, 3):
                waves = []

                def run_many(ds):
                    waves.append(list(ds))
                    return {d: d > threshold for d in ds}

                results = {d: d > threshold for d in GRID}
                lo, hi, n = s6.bisect_waves(results, run_many, 0.1, levels)
                self.assertEqual((round(lo, 6), round(hi, 6)), (round(lo1, 6), round(hi1, 6)), (threshold, levels))
                self.assertEqual(len(waves), math.ceil(n1 / levels), (threshold, levels, waves))
                self.assertTrue(all(len(w) <= 2 ** levels - 1 for w in waves))
                self.assertEqual(n, sum(len(w) for w in waves))
                self.assertGreaterEqual(n, n1)  # the price: runs off the path

    def test_undecided_point_in_a_wave(self):
        # an undecided run off the final path does not stop the bisection; on it, it does
        results = {3.6: False, 4.4: True}
        lo, hi, n = s6.bisect_waves(results, lambda ds: {d: (None if abs(d - 4.2) < 1e-9 else d > 3.95) for d in ds},
                                    0.1, 2)
        self.assertEqual((round(lo, 6), round(hi, 6)), (3.9, 4.0))  # 4.0 passed, 4.2 undecided (off the path), 3.8 and 3.9 not
        results = {3.6: False, 4.4: True}
        waves = []

        def run_many(ds):
            waves.append(sorted(round(d, 6) for d in ds))
            return {d: (None if abs(d - 3.8) < 1e-9 else d > 3.95) for d in ds}

        lo, hi, n = s6.bisect_waves(results, run_many, 0.1, 2)
        # 3.8 undecided on the path: stepped around, both halves' midpoints in one wave
        self.assertEqual((round(lo, 6), round(hi, 6)), (3.9, 4.0))
        self.assertEqual(waves, [[3.8, 4.0, 4.2], [3.7, 3.9]])
        # threshold 3.85: 3.9 passed and 3.7 not; the undecided 3.8 is the only point left
        # inside (3.7, 3.9), so the bracket stays 0.2 wide
        results = {3.6: False, 4.4: True}
        lo, hi, n = s6.bisect_waves(results, lambda ds: {d: (None if abs(d - 3.8) < 1e-9 else d > 3.85) for d in ds},
                                    0.1, 2)
        self.assertEqual((round(lo, 6), round(hi, 6), n), (3.7, 3.9, 4))
        results = {3.6: False, 4.4: True}
        lo, hi, n = s6.bisect_waves(results, lambda ds: {d: (None if abs(d - 4.0) < 1e-9 else False) for d in ds}, 0.1, 2)
        # the first midpoint undecided, but 4.2 not passed brackets the threshold without it
        self.assertEqual((round(lo, 6), round(hi, 6)), (4.3, 4.4))
        results = {3.6: False, 4.4: True}
        lo, hi, n = s6.bisect_waves(results, lambda ds: {d: None for d in ds}, 0.1, 2)
        self.assertEqual((lo, hi, n), (3.6, 4.4, 0))  # nothing decided: stop where it began

    def test_all_passed_or_all_blocked(self):
        for passing, want in ((True, (None, 2.8)), (False, (8.4, None))):
            results = {d: passing for d in GRID}
            lo, hi, steps = s6.bisect(results, lambda d: self.fail("no run expected"), 0.1)
            self.assertEqual((lo, hi), want)
            self.assertEqual(steps, 0)

    def test_known_undecided_runs_are_not_run_again(self):
        # 3.8 unstable in an earlier report: stepped around without running it
        calls = []
        results = {3.6: False, 4.0: True}
        lo, hi, steps = s6.bisect_waves(results, lambda ds: {d: calls.append(d) or d > 3.95 for d in ds}, 0.1,
                                        undecided=[3.8])
        self.assertEqual(calls, [3.9])
        self.assertEqual((lo, hi, steps), (3.9, 4.0, 1))

    def test_undecided_run_stops(self):
        # every run undecided: the midpoint 5.6 and, stepping around it, 7.0 then 4.2; then stop
        calls = []
        results = {8.4: True, 2.8: False}
        lo, hi, steps = s6.bisect(results, lambda d: calls.append(round(d, 6)), 0.1)
        self.assertEqual((lo, hi, steps), (2.8, 8.4, 0))
        self.assertEqual(calls, [5.6, 7.0, 4.2])

    def test_an_unstable_midpoint_is_stepped_around(self):
        # the S6 quick case: bracket (3.6, 4.0), 3.8 unstable; one run at a time
        for threshold, want, want_calls in ((3.74, None, [3.8, 3.9, 3.75, 3.68]),  # 3.9 passed: plain from (3.6, 3.9)
                                            (3.95, (3.9, 4.0), [3.8, 3.9]),  # 3.9 not passed: done
                                            (3.85, (3.82, 3.9), [3.8, 3.9, 3.75, 3.82])):  # 3.8 not met again
            calls = []

            def run(d):
                calls.append(round(d, 6))
                return None if abs(d - 3.8) < 1e-9 else d > threshold

            results = {3.6: False, 4.0: True}
            lo, hi, steps = s6.bisect(results, run, 0.1)
            self.assertLessEqual(lo, threshold)
            self.assertGreater(hi, threshold)
            if want:
                self.assertEqual((round(lo, 6), round(hi, 6)), want, (threshold, calls))
            else:
                self.assertLessEqual(hi - lo, 0.1 + 1e-9, (threshold, calls))
            if want_calls:
                self.assertEqual(calls, want_calls, threshold)
            self.assertEqual(calls[0], 3.8)
            self.assertEqual(calls.count(3.8), 1)  # never run twice

    def test_non_monotonic_results_bracket_below_the_smallest_pass(self):
        # a passing 3.6 below a blocked 4.4: the bracket is under the smallest passing diameter
        self.assertEqual(s6.bracket({8.4: True, 4.4: False, 3.6: True, 2.8: False}), (2.8, 3.6))


def write_run(study, p, d, outcome, t_outlet, wall=12.5, unstable=False, end_time=None, cells=None, version="test-1"):
    import h5py
    out = s6.run_dir(study, p, d)
    os.makedirs(out)
    with open(os.path.join(out, "wall_seconds"), "w") as f:
        f.write(f"{wall} 130\n{wall} 0\n")
    with open(os.path.join(out, "done"), "w") as f:
        f.write("unstable\n" if unstable else "finished\n")
    with h5py.File(os.path.join(out, "cells.h5"), "w") as h:
        if version is not None:
            h.attrs["version"] = version
        ev = h.create_group("events")
        ev.attrs["outcome"] = outcome
        ev.attrs["passage_limit_diameter_um"] = 2.724
        ev["t_outlet"] = np.array([t_outlet, -1.0])
        if cells is not None:  # {"cell": [...], "area_ratio": [...], "V_over_Vrest": [...], "V_rest": V[, "wall_gap": [...]]}
            h.attrs["V_rest_um3"] = cells["V_rest"]
            g = h.create_group("cells")
            for k in ("cell", "area_ratio", "V_over_Vrest", "wall_gap"):
                if k in cells:
                    g[k] = np.array(cells[k], dtype=float)
    with open(os.path.join(out, "scene.toml"), "w") as f:  # as flowsolver resolves it (a part)
        f.write(f"[drive]\ninlet_pressure = {float(p)}\n\n[sph]\nbackground_pressure = {float(p)}\ndp = 0.5\n")
        if end_time is not None:
            f.write(f"\n[run]\nend_time = {end_time}\n")


def fake_solver(tmp, version="v"):
    """A flowsolver stand-in that reports `version` for --version and fails to run anything."""
    solver = os.path.join(tmp, "solver")
    with open(solver, "w") as f:
        f.write(f'#!/bin/sh\nif [ "$1" = --version ]; then echo {version}; exit 0; fi\nexit 1\n')
    os.chmod(solver, 0o755)
    return solver


def earlier_report(tmp, rows):
    """An earlier report's times.csv in tmp with these rows (PREVIOUS_COLUMNS), and a study folder."""
    prev = os.path.join(tmp, "times.csv")
    with open(prev, "w") as f:
        f.write(",".join(s6.PREVIOUS_COLUMNS) + "\n" + "".join(r + "\n" for r in rows))
    return prev, os.path.join(tmp, "study")


def run_args(study, solver, prev):
    """s6.py run's arguments at 1000 Pa but the diameter, with an earlier report."""
    return ["--study", study, "--solver", solver, "--scene", "s.toml", "--membrane", "m.h5", "--tmax", "2.4",
            "--pressure", "1000", "--previous", prev]


class PassageLimit(unittest.TestCase):
    def test_capsule_and_sphere(self):
        r, L = 1.3, 10.0
        A, V = 2 * math.pi * r * L + 4 * math.pi * r * r, math.pi * r * r * L + 4 / 3 * math.pi * r ** 3
        self.assertAlmostEqual(s6.passage_limit(A, V), 2 * r, delta=1e-9)
        R = 2.0
        self.assertAlmostEqual(s6.passage_limit(4 * math.pi * R * R * (1 + 1e-13), 4 / 3 * math.pi * R ** 3), 2 * R, delta=1e-5)
        self.assertAlmostEqual(s6.passage_limit(120.139, 76.526), 2.724, delta=0.001)  # the quick cell (README)
        with self.assertRaises(ValueError):
            s6.passage_limit(4 * math.pi * R * R * 0.99, 4 / 3 * math.pi * R ** 3)  # less area than its sphere
        # more area lowers the limit; less volume too
        self.assertLess(s6.passage_limit(120.139 * 1.055, 76.526), s6.passage_limit(120.139, 76.526))
        self.assertLess(s6.passage_limit(120.139, 76.526 * 0.99), s6.passage_limit(120.139, 76.526))

    def test_leading_cells_largest_dilation_from_a_run(self):
        a0, v_rest = 120.139, 76.526
        limit0 = s6.passage_limit(a0, v_rest)
        with tempfile.TemporaryDirectory() as study:
            write_run(study, 1000, 3.8, "passed", 2.3,
                      cells={"cell": [1, 2, 1, 2, 1], "area_ratio": [1.0, 1.2, 1.05, 1.3, 1.01],
                             "V_over_Vrest": [1.0, 1.0, 0.99, 1.0, 1.0], "V_rest": v_rest})
            import h5py
            with h5py.File(os.path.join(s6.run_dir(study, 1000, 3.8), "cells.h5"), "r") as h:
                area, vol, lim = s6.dilation(h, limit0)
            self.assertEqual((area, vol), (1.05, 0.99))  # cell 1's largest, not cell 2's
            self.assertAlmostEqual(lim, s6.passage_limit(a0 * 1.05, v_rest * 0.99), delta=1e-9)
            r = s6.read_run(study, 1000, 3.8)  # the events' limit is 2.724 (write_run)
            self.assertAlmostEqual(r["max_area"], 1.05)
            s6.report(study, [1000], 0.1, "test")
            import csv
            with open(os.path.join(study, "times.csv")) as f:
                row = next(csv.DictReader(f))
            self.assertEqual(row["max_area_ratio"], "1.0500")
            self.assertAlmostEqual(float(row["passage_limit_dilated_um"]), r["limit_dilated"], delta=6e-4)
            self.assertLess(r["limit_dilated"], 2.724)
            md = open(os.path.join(study, "critical_diameter.md")).read()
            self.assertIn("A/A0 1.0500 (1000 Pa, d_c 3.8 um)", md)
            # the report's times.csv reads back as an earlier report, its new columns with it
            prev = s6.read_previous(os.path.join(study, "times.csv"))
            self.assertAlmostEqual(prev[1000.0][0]["max_area"], 1.05)
            # a cells.h5 that records A0 (A0_um2) is taken at its word, not derived from the limit
            with h5py.File(os.path.join(s6.run_dir(study, 1000, 3.8), "cells.h5"), "r+") as h:
                h.attrs["A0_um2"] = 125.0
            with h5py.File(os.path.join(s6.run_dir(study, 1000, 3.8), "cells.h5"), "r") as h:
                self.assertAlmostEqual(s6.dilation(h, limit0)[2], s6.passage_limit(125.0 * 1.05, v_rest * 0.99),
                                       delta=1e-9)

    def test_thinnest_film_over_every_cell_and_sample(self):
        with tempfile.TemporaryDirectory() as study:
            # earlier rows of a resumed older run have no gap (NaN); cell 2 comes closest
            write_run(study, 1000, 3.8, "passed", 2.3,
                      cells={"cell": [1, 2, 1, 2], "area_ratio": [1.0, 1.0, 1.01, 1.01],
                             "V_over_Vrest": [1.0] * 4, "V_rest": 76.5, "wall_gap": [float("nan"), 0.9, 0.41, 0.37]})
            write_run(study, 1000, 5.2, "passed", 1.0,
                      cells={"cell": [1, 2], "area_ratio": [1.0, 1.0], "V_over_Vrest": [1.0, 1.0], "V_rest": 76.5,
                             "wall_gap": [0.8, 0.7]})
            self.assertAlmostEqual(s6.read_run(study, 1000, 3.8)["wall_gap"], 0.37)
            s6.report(study, [1000], 0.1, "test")
            import csv
            with open(os.path.join(study, "times.csv")) as f:
                rows = {r["d_c_um"]: r for r in csv.DictReader(f)}
            self.assertEqual((rows["3.8"]["min_wall_gap_um"], rows["5.2"]["min_wall_gap_um"]), ("0.370", "0.700"))
            md = open(os.path.join(study, "critical_diameter.md")).read()
            self.assertIn("thinnest plasma film between a membrane and the wall in these runs, 0.370 um "
                          "(1000 Pa, d_c 3.8 um", md)
            prev = s6.read_previous(os.path.join(study, "times.csv"))
            self.assertAlmostEqual(min(r["wall_gap"] for r in prev[1000.0]), 0.37)
        with tempfile.TemporaryDirectory() as study:  # a run without the column: no film figure
            write_run(study, 1000, 5.2, "passed", 1.0)
            self.assertTrue(math.isnan(s6.read_run(study, 1000, 5.2)["wall_gap"]))

    def test_a_run_without_cell_series_has_no_dilation(self):
        with tempfile.TemporaryDirectory() as study:
            write_run(study, 1000, 5.2, "passed", 1.0)
            r = s6.read_run(study, 1000, 5.2)
            self.assertTrue(math.isnan(r["max_area"]) and math.isnan(r["limit_dilated"]))


class PressureScaling(unittest.TestCase):
    def test_times_scaled_to_the_highest_pressure_passed(self):
        def row(p, d, outcome, t):
            return {"p": float(p), "d": float(d), "outcome": outcome, "t_outlet": t}
        rows = [row(1000, 8.4, "passed", 0.53), row(500, 8.4, "passed", 1.07), row(250, 8.4, "passed", 2.2),
                row(1000, 6.0, "passed", 0.78), row(500, 6.0, "not passed by T_max", math.nan),
                row(500, 5.2, "passed", 2.1), row(250, 5.2, "passed", 4.4), row(1000, 4.4, "blocked", math.nan)]
        got = s6.pressure_scaling(rows)
        self.assertEqual([(d, p_ref) for d, p_ref, _ in got], [(8.4, 1000.0), (5.2, 500.0)])  # 6.0: one pressure
        self.assertAlmostEqual(got[0][2][1000.0], 0.53)
        self.assertAlmostEqual(got[0][2][500.0], 0.535)
        self.assertAlmostEqual(got[0][2][250.0], 0.55)
        self.assertAlmostEqual(got[1][2][250.0], 2.2)
        self.assertEqual(s6.pressure_scaling([]), [])


class Report(unittest.TestCase):
    def test_report_from_run_directories(self):
        with tempfile.TemporaryDirectory() as study:
            for d in GRID[:6]:
                write_run(study, 1000, d, "passed", float(s6.divergent(d, 0.5, 0.6, 3.8, 1.0)))
            write_run(study, 1000, 3.6, "blocked", -1)
            write_run(study, 1000, 2.8, "not passed by T_max", -1, end_time=2.4)
            write_run(study, 500, 8.4, "passed", 1.4)
            write_run(study, 500, 2.8, "blocked", -1, unstable=True)
            os.makedirs(s6.run_dir(study, 500, 5.2))  # started, not finished
            s6.report(study, [1000, 500], 0.1, "test")
            for name in ("times.csv", "critical_diameter.csv", "critical_diameter.md", "s6_times.png", "s6_map.png"):
                self.assertTrue(os.path.getsize(os.path.join(study, name)) > 0, name)
            import csv
            with open(os.path.join(study, "critical_diameter.csv")) as f:
                rows = {r["p_in_Pa"]: r for r in csv.DictReader(f)}
            self.assertAlmostEqual(float(rows["1000"]["d_star_fit_um"]), 3.8, delta=0.02)
            self.assertEqual((rows["1000"]["bracket_lo_um"], rows["1000"]["bracket_hi_um"]), ("3.6", "4.4"))
            self.assertEqual(rows["1000"]["wall_s"], "200")  # 8 runs x 2 tries x 12.5 s
            self.assertEqual(rows["500"]["d_star_fit_um"], "")
            self.assertIn("too few", rows["500"]["note"])
            with open(os.path.join(study, "times.csv")) as f:
                outcomes = [line.split(",")[2] for line in f.read().splitlines()[1:]]
            self.assertEqual(outcomes.count("unstable"), 1)
            with open(os.path.join(study, "times.csv")) as f:
                unstable = [r for r in csv.DictReader(f) if r["outcome"] == "unstable"]
            self.assertEqual(unstable[0]["version"], "test-1")  # an unstable run names its version too
            self.assertEqual(outcomes.count("missing"), 1)
            md = open(os.path.join(study, "critical_diameter.md")).read()
            self.assertIn("2.724", md)
            self.assertNotIn("Not a result", md)  # one version made every row
            # 8.4 um passed at both pressures: 1.4 ms at 500 Pa is 0.7 ms scaled to 1000 Pa
            t1000 = float(s6.divergent(8.4, 0.5, 0.6, 3.8, 1.0))
            self.assertIn(f"| 8.4 | {t1000:.4f} | 0.7000 | {0.7 / t1000:.3f} |", md)
            self.assertIn("Background pressure (sph.background_pressure): 500 Pa at 500 Pa, 1000 Pa at 1000 Pa", md)
            with open(os.path.join(study, "times.csv")) as f:
                pb = {(r["p_in_Pa"], r["d_c_um"]): r["background_pressure_Pa"] for r in csv.DictReader(f)}
            self.assertEqual(pb[("1000", "8.4")], "1000")
            self.assertEqual(pb[("500", "5.2")], "")  # not finished: no scene read
            with open(os.path.join(study, "times.csv")) as f:
                cap = {(r["p_in_Pa"], r["d_c_um"]): r["t_max_ms"] for r in csv.DictReader(f)}
            self.assertEqual(cap[("1000", "2.8")], "2.4")  # the run's time cap, read from its scene
            self.assertEqual(cap[("1000", "3.6")], "")     # a scene without run.end_time: none

    def test_a_table_of_several_versions_or_a_dirty_tree_is_not_a_result(self):
        # MODEL.md: a published result is made by one committed version; the report says so in
        # its first lines and across both figures, and names what is wrong
        cases = ((("abc1234", "abc1234"), None),
                 (("abc1234", "def5678"), "2 program versions made its rows"),
                 (("abc1234-dirty", "abc1234-dirty"), "an uncommitted tree (-dirty) made it"),
                 (("abc1234", "abc1234-dirty"), "2 program versions made its rows; 1 of them an uncommitted tree (-dirty)"),
                 (("abc1234", None), "1 row records no version"))
        for versions, why in cases:
            with tempfile.TemporaryDirectory() as study:
                write_run(study, 1000, 8.4, "passed", 0.6, version=versions[0])
                write_run(study, 1000, 6.8, "passed", 0.7, version=versions[1])
                s6.report(study, [1000], 0.1, "test")
                md = open(os.path.join(study, "critical_diameter.md")).read()
                head = md.split("\n\n")[1]
                if why is None:
                    self.assertNotIn("Not a result", md, versions)
                else:
                    self.assertTrue(head.startswith(f"**Not a result: {why}"), (versions, head))
                self.assertEqual(s6.provenance([{"version": v or "", "outcome": "passed"} for v in versions]), why)

    def test_an_unstable_run_inside_the_bracket_is_named(self):
        import csv
        with tempfile.TemporaryDirectory() as study:
            for d, t in ((8.4, 0.53), (6.8, 0.64), (5.2, 1.02), (4.4, 1.6), (4.0, 2.05)):
                write_run(study, 1000, d, "passed", t)
            write_run(study, 1000, 3.6, "not passed by T_max", -1, end_time=2.4)
            write_run(study, 1000, 3.8, "running", -1, unstable=True)
            write_run(study, 1000, 2.8, "running", -1, unstable=True)  # outside the bracket: not named
            s6.report(study, [1000], 0.1, "test")
            with open(os.path.join(study, "critical_diameter.csv")) as f:
                (row,) = list(csv.DictReader(f))
            self.assertEqual((row["bracket_lo_um"], row["bracket_hi_um"]), ("3.6", "4"))
            self.assertTrue(row["note"].endswith("; inside the bracket: 3.8 um unstable"), row["note"])

    def test_rows_of_an_earlier_report_count_where_their_runs_are_gone(self):
        import csv
        with tempfile.TemporaryDirectory() as tmp:
            first, second = os.path.join(tmp, "first"), os.path.join(tmp, "second")
            for d in GRID[:6]:
                write_run(first, 1000, d, "passed", float(s6.divergent(d, 0.5, 0.6, 3.8, 1.0)))
            write_run(first, 1000, 3.6, "not passed by T_max", -1, end_time=2.4)
            write_run(first, 1000, 2.8, "blocked", -1, unstable=True)
            os.makedirs(s6.run_dir(first, 1000, 4.0))  # started there, not finished
            s6.report(first, [1000], 0.1, "test")
            earlier = os.path.join(first, "times.csv")
            # the raw outputs are gone; a new study has only the bisection's run at 4.0 and a
            # re-run of 5.2 (which replaces the earlier row)
            write_run(second, 1000, 4.0, "passed", 2.05, wall=100)
            write_run(second, 1000, 5.2, "passed", 1.5, wall=50)
            prev = s6.read_previous(earlier)
            self.assertEqual(sorted(r["d"] for r in prev[1000.0]), [2.8, 3.6, 4.4, 5.2, 6.0, 6.8, 7.6, 8.4])
            self.assertEqual(s6.bracket({r["d"]: s6.decided(r) for r in s6.runs_at(second, 1000, prev)
                                         if s6.decided(r) is not None}), (3.6, 4.0))
            # the bisection starts from the earlier bracket: its next run is 3.8
            asked = []

            def run_many(ds):
                asked.extend(ds)
                return {d: d >= 3.75 for d in ds}
            results = {r["d"]: s6.decided(r) for r in s6.runs_at(second, 1000, prev) if s6.decided(r) is not None}
            lo, hi, steps = s6.bisect_waves(results, run_many, 0.1)
            self.assertEqual((round(lo, 6), round(hi, 6), steps), (3.7, 3.8, 2))
            self.assertEqual([round(d, 6) for d in asked], [3.8, 3.7])
            s6.report(second, [1000], 0.1, "test", previous=prev)
            with open(os.path.join(second, "times.csv")) as f:
                rows = {r["d_c_um"]: r for r in csv.DictReader(f)}
            self.assertEqual(rows["4"]["source"], "run directory")
            self.assertEqual(rows["5.2"]["t_outlet_ms"], "1.5")  # this study's run wins
            self.assertEqual(rows["5.2"]["source"], "run directory")
            self.assertEqual(rows["6"]["source"], os.path.abspath(earlier))
            self.assertEqual(rows["3.6"]["outcome"], "not passed by T_max")
            self.assertEqual(rows["3.6"]["t_max_ms"], "2.4")
            self.assertEqual(rows["2.8"]["outcome"], "unstable")
            self.assertEqual(rows["8.4"]["version"], "test-1")
            with open(os.path.join(second, "critical_diameter.csv")) as f:
                summary = next(csv.DictReader(f))
            self.assertEqual((summary["bracket_lo_um"], summary["bracket_hi_um"]), ("3.6", "4"))
            self.assertEqual(summary["runs"], "9")
            self.assertEqual(summary["wall_s"], str(7 * 25 + 2 * 100 + 2 * 50))  # 7 earlier rows x 25 s + the two runs here
            md = open(os.path.join(second, "critical_diameter.md")).read()
            self.assertIn("7 of the 9 rows are an earlier report's", md)
            # a report of the second study can itself be carried on: the rows keep their origin
            again = s6.read_previous(os.path.join(second, "times.csv"))
            src = {r["d"]: r["source"] for r in again[1000.0]}
            self.assertEqual(src[6.0], os.path.abspath(earlier))
            self.assertEqual(src[4.0], os.path.abspath(os.path.join(second, "times.csv")))

    def test_a_bad_earlier_report_is_refused_with_file_line_and_column(self):
        header = ",".join(s6.PREVIOUS_COLUMNS)
        good = "1000,4,passed,2.04639,7947.0,v,1000,2.4"
        cases = {
            "p_in,d_c\n1000,4\n": "line 1",
            f"{header}\n1000,4,passed,,7947.0,v,1000,2.4\n": "line 2: column t_outlet_ms",
            f"{header}\n{good}\n1000,abc,passed,1,1,v,1000,2.4\n": "line 3: column d_c_um",
            f"{header}\n1000,4,stuck,1,1,v,1000,2.4\n": "line 2: column outcome",
            f"{header}\n1000,4,passed,nan,1,v,1000,2.4\n": "line 2: column t_outlet_ms",
            f"{header}\n1000,4,passed,1,-3,v,1000,2.4\n": "line 2: column wall_s",
            f"{header}\n1000,4,passed,1\n": "line 2: expected 8 columns",
            f"{header}\n{good}\n{good}\n": ":3: p_in 1000 Pa, d_c 4 um again (line 2 has it",
            # near-duplicates are one run directory: 3.8 and 3.8001 (the later had silently won, moving
            # the bracket), 1000 and 1e3 Pa
            f"{header}\n1000,3.8,passed,1,1,v,1000,2.4\n1000,3.8001,blocked,,1,v,1000,2.4\n":
                ":3: p_in 1000 Pa, d_c 3.8 um again (line 2 has it",
            f"{header}\n{good}\n1e3,4.0,passed,1,1,v,1000,2.4\n": ":3: p_in 1000 Pa, d_c 4 um again",
        }
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "times.csv")
            for text, want in cases.items():
                with open(path, "w") as f:
                    f.write(text)
                with self.assertRaises(SystemExit) as e:
                    s6.read_previous(path)
                self.assertIn(path, str(e.exception))
                self.assertIn(want, str(e.exception), text)
            with open(path, "w") as f:
                f.write(f"{header}\n{good}\n1000,3.8,missing,,,,,\n")
            self.assertEqual([r["d"] for r in s6.read_previous(path)[1000.0]], [4.0])  # missing rows left out
            with self.assertRaises(SystemExit) as e:
                s6.read_previous(os.path.join(tmp, "absent.csv"))
            self.assertIn("absent.csv", str(e.exception))

    def test_lists_are_canonical_and_duplicates_refused(self):
        self.assertEqual(s6.numbers("1000 500 1.5e3", "S6_PRESSURES"), [1000.0, 500.0, 1500.0])
        for text, want in (("1000 1e3", "'1000' and '1e3' are the same value (1000)"),
                           ("3.8 3.80", "'3.8' and '3.80' are the same value (3.8)"),
                           ("3.8001", "more than 3 decimals"), ("4 -1", "positive finite"), ("4 x", "'x'"),
                           ("", "at least one number"), ("nan", "positive finite"), ("inf", "positive finite")):
            with self.assertRaises(SystemExit) as e:
                s6.numbers(text, "S6_DIAMETERS")
            self.assertIn(want, str(e.exception), text)
            self.assertIn("S6_DIAMETERS", str(e.exception))
        # the command line the Makefiles call (scripts/canon.py): canonical values, exit 2 on a duplicate
        canon = os.path.join(s6.SCRIPTS, "canon.py")
        out = subprocess.run([sys.executable, canon, "--what", "S4_FACTORS", "0.10", "1.0", "1e1"], capture_output=True,
                             text=True)
        self.assertEqual((out.returncode, out.stdout.strip()), (0, "0.1 1 10"))
        out = subprocess.run([sys.executable, canon, "--what", "S4_FACTORS", "1", "1.0"], capture_output=True, text=True)
        self.assertEqual(out.returncode, 2)
        self.assertIn("S4_FACTORS: '1' and '1.0' are the same value", out.stderr)

    def test_a_run_directory_not_named_canonically_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            os.makedirs(os.path.join(tmp, "p_1000", "d_3.80"))
            with self.assertRaises(SystemExit) as e:
                s6.runs_at(tmp, 1000)
            self.assertIn("d_3.80: not a run directory name of this study (d_3.8 would be)", str(e.exception))

    def test_bisect_refuses_one_pressure_twice(self):
        with tempfile.TemporaryDirectory() as tmp:
            args = ["bisect", "--study", tmp, "--solver", "x", "--scene", "s.toml", "--membrane", "m.h5", "--tmax", "2.4",
                    "--pressures", "1000 1000", "--jobs", "2"]
            with self.assertRaises(SystemExit) as e:
                s6.main(args)
            self.assertIn("'1000' and '1000' are the same value", str(e.exception))

    def test_a_grid_run_covered_by_an_earlier_report_is_not_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            prev, study = earlier_report(tmp, ["1000,4,passed,2.04639,7947.0,v,1000,2.4", "1000,3.8,unstable,,614,v,1000,2.4"])
            common = run_args(study, fake_solver(tmp), prev)  # the solver says it is version "v", the rows
            for d in ("4", "3.8"):  # covered (passed, unstable): nothing is run, nothing is made
                self.assertEqual(s6.main(["run", "--diameter", d] + common), 0)
                self.assertFalse(os.path.exists(s6.run_dir(study, 1000, float(d))))
            # not covered: it is run (here the solver does not exist, so the launch fails)
            self.assertNotEqual(s6.main(["run", "--diameter", "3.7"] + common), 0)
            self.assertTrue(os.path.exists(os.path.join(s6.run_dir(study, 1000, 3.7), "launch.log")))
            # a finished run here is this study's: the earlier row does not stand in for it
            write_run(study, 1000, 4.0, "passed", 2.0)
            self.assertIsNone(s6.previous_row(s6.read_previous(prev), study, 1000, 4.0))

    def test_earlier_rows_of_another_version_count_only_when_told(self):
        # one version per table (#33): an earlier row counts only when the version that would run
        # (the solver's) or that made this study's runs (report) made it, unless
        # --previous-any-version (S6_PREVIOUS_ANY_VERSION=1)
        import contextlib
        import io
        with tempfile.TemporaryDirectory() as tmp:
            prev, study = earlier_report(tmp, ["1000,4,passed,2.04639,7947.0,w,1000,2.4", "1000,6,passed,1.2,50,v,1000,2.4"])
            common = run_args(study, fake_solver(tmp), prev)
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                self.assertNotEqual(s6.main(["run", "--diameter", "4"] + common), 0)  # made by w: run again
            self.assertIn("1 earlier row left out: made by w, not v", out.getvalue())
            self.assertEqual(s6.main(["run", "--diameter", "6"] + common), 0)  # made by v: not run
            self.assertFalse(os.path.exists(os.path.join(s6.run_dir(study, 1000, 6.0), "launch.log")))
            shutil_rm = __import__("shutil").rmtree
            shutil_rm(s6.run_dir(study, 1000, 4.0))
            self.assertEqual(s6.main(["run", "--diameter", "4", "--previous-any-version"] + common), 0)
            # report: this study's own runs were made by v; the w row is left out unless told
            write_run(study, 1000, 8.4, "passed", 0.6, version="v")
            rep = ["report", "--study", study, "--pressures", "1000", "--previous", prev]
            with contextlib.redirect_stdout(io.StringIO()):
                s6.main(rep)
            with open(os.path.join(study, "times.csv")) as f:
                got = sorted(r["d_c_um"] for r in csv.DictReader(f))
            self.assertEqual(got, ["6", "8.4"])
            self.assertNotIn("Not a result", open(os.path.join(study, "critical_diameter.md")).read())
            with contextlib.redirect_stdout(io.StringIO()):
                s6.main(rep + ["--previous-any-version"])
            with open(os.path.join(study, "times.csv")) as f:
                got = sorted(r["d_c_um"] for r in csv.DictReader(f))
            self.assertEqual(got, ["4", "6", "8.4"])
            self.assertIn("Not a result: 2 program versions", open(os.path.join(study, "critical_diameter.md")).read())

    def test_run_refuses_a_non_finite_or_non_positive_number(self):
        # argparse's float takes 'nan' and 'inf': a run directory p_nan/d_2.8 was made
        with tempfile.TemporaryDirectory() as tmp:
            base = ["run", "--study", tmp, "--solver", "x", "--scene", "s.toml", "--membrane", "m.h5"]
            for bad in (["--tmax", "2.4", "--pressure", "nan", "--diameter", "2.8"],
                        ["--tmax", "2.4", "--pressure", "1000", "--diameter", "inf"],
                        ["--tmax", "-1", "--pressure", "1000", "--diameter", "2.8"],
                        ["--tmax", "2.4", "--pressure", "1000", "--diameter", "2.8", "--background-pressure", "-5"]):
                err = io.StringIO()
                with contextlib.redirect_stderr(err), self.assertRaises(SystemExit) as e:
                    s6.main(base + bad)
                self.assertEqual(e.exception.code, 2, bad)
                self.assertIn("expected a finite number", err.getvalue(), bad)
            self.assertEqual(os.listdir(tmp), [])

    def test_bad_pressure_list(self):
        with self.assertRaises(SystemExit):
            s6.numbers("1000 abc", "S6_PRESSURES")
        with self.assertRaises(SystemExit):
            s6.numbers("-5", "S6_PRESSURES")


if __name__ == "__main__":
    unittest.main()
