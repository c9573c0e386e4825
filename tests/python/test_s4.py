"""Tests of pipelines/s4/s4.py (issue #10, S4): the per-factor averages of the cells' largest energies
over the common window and over the run, the rest check, and the states, on synthetic run
directories (cells.csv, scene.toml, done) as flowsolver and flow_run.sh write them."""
import csv
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pipelines", "s4"))
import s4  # noqa: E402

HEADER = "time_ms,cell,x_um,DI,E_total_J,Eb_over_Kb_um,E_bending_J\n"


def make_run(d, samples, done="finished", throat=30.0):
    """samples: {cell: [(t, x, DI, E, Eb, E_B)]}; E_B defaults to 1e-18 J when a sample has five values"""
    os.makedirs(d)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write(f"[capillary]\nconstriction_x = {throat}\n")
    with open(os.path.join(d, "cells.csv"), "w") as f:
        f.write("# flowsolver per-cell diagnostics; rbcflow 0.1.0 (git test)\n" + HEADER)
        for t_index in range(max(len(v) for v in samples.values())):
            for c, v in sorted(samples.items()):
                if t_index < len(v):
                    row = (*v[t_index], 1e-18)[:6]
                    f.write(",".join(str(a) for a in (row[0], c, *row[1:])) + "\n")
    if done:
        with open(os.path.join(d, "done"), "w") as f:
            f.write(done + "\n")
    with open(os.path.join(d, "wall_seconds"), "w") as f:
        f.write("12.5 0\n")


class Report(unittest.TestCase):
    def test_common_window_and_rest(self):
        with tempfile.TemporaryDirectory() as study:
            # x1: 0.4 ms long; cell k's energy rises linearly to (k + 1) e-18 J at the end
            make_run(os.path.join(study, "kb_1"),
                     {k: [(0.1 * i, 20 + 5 * i, 1.0, (k + 1) * 1e-18 * i / 4, 0.1 * i) for i in range(5)] for k in (1, 2)})
            # x10: 0.2 ms long (T_c), then stopped at the cap short of the throat; a peak at 0.1 ms;
            # bending energy 4e-18 J at rest, cell k's peaks at (2 + k) x that at 0.1 ms
            make_run(os.path.join(study, "kb_10"),
                     {k: [(0.0, 20, 1.0, 5e-18, 0.0, 4e-18), (0.1, 21, 1.1, 9e-18 * k, 0.5, 4e-18 * (2 + k)),
                          (0.2, 22, 1.2, 7e-18, 0.2, 6e-18)] for k in (1, 2)})
            make_run(os.path.join(study, "rest_kb_1"), {k: [(0.0, 10, 1.5, 1e-18, 0.0), (0.05, 10, 1.5, 1e-18, 0.01)]
                                                       for k in (1, 2)})
            make_run(os.path.join(study, "rest_kb_10"), {k: [(0.0, 10, 1.5, 1e-18, 0.0), (0.05, 10, 1.4, 1e-18, 0.3)]
                                                        for k in (1, 2)})
            s4.main(["--study", study, "--factors", "1 10 20", "--past", "10", "--preset", "test"])
            for name in ("s4.csv", "s4_summary.csv", "s4.md", "s4_energy.png", "s4_vs_kb.png"):
                self.assertTrue(os.path.getsize(os.path.join(study, name)) > 0, name)
            self.assertFalse(os.path.exists(os.path.join(study, "s4_shapes.png")))  # no frames rendered
            with open(os.path.join(study, "s4_summary.csv")) as f:
                rows = {r["kb_factor"]: r for r in csv.DictReader(f)}
            self.assertEqual(rows["1"]["state"], "done")  # x = 40 = throat + 10
            self.assertEqual(rows["10"]["state"], "stopped at the time cap")
            self.assertEqual(rows["20"]["state"], "missing")
            self.assertAlmostEqual(float(rows["1"]["t_common_ms"]), 0.2)
            # x1 over t <= 0.2: cell 1 reaches 1e-18, cell 2 2e-18 -> mean 1.5e-18 (the run: 3e-18 / 2 ... (2+3)/2)
            self.assertAlmostEqual(float(rows["1"]["mean_max_E_total_J_common"]) / 1e-18, (0.5 * 2 + 0.5 * 3) / 2)
            self.assertAlmostEqual(float(rows["1"]["mean_max_E_total_J_run"]) / 1e-18, (2 + 3) / 2)
            self.assertAlmostEqual(float(rows["10"]["mean_max_E_total_J_common"]) / 1e-18, (9 + 18) / 2)
            self.assertAlmostEqual(float(rows["10"]["mean_max_Eb_over_Kb_um_common"]), 0.5)
            self.assertAlmostEqual(float(rows["10"]["mean_max_EB_ratio_common"]), (3 + 4) / 2)
            self.assertAlmostEqual(float(rows["10"]["mean_max_EB_ratio_run"]), (3 + 4) / 2)
            self.assertAlmostEqual(float(rows["1"]["mean_max_EB_ratio_run"]), 1.0)  # E_B constant
            with open(os.path.join(study, "s4.csv")) as f:
                samples = [r for r in csv.DictReader(f) if r["kb_factor"] == "10" and r["cell"] == "2"]
            for r, want in zip(samples, [1.0, 4.0, 1.5], strict=True):
                self.assertAlmostEqual(float(r["EB_over_EB0"]), want)
            self.assertAlmostEqual(float(rows["10"]["rest_DI_end"]), 1.4)
            self.assertAlmostEqual(float(rows["10"]["rest_Eb_over_Kb_end_um"]), 0.3)
            self.assertEqual(rows["20"]["rest_state"], "missing")
            with open(os.path.join(study, "s4.md")) as f:
                md = f.read()
            self.assertIn("| 10 | finished (0.0500 ms) | 1.5000 | 1.4000 | -0.1000 |", md)
            self.assertIn("| 20 | missing |", md)
            self.assertIn("rbcflow 0.1.0 (git test)", md)

    def test_no_rest_bending_energy_names_the_cell(self):
        with tempfile.TemporaryDirectory() as study:
            make_run(os.path.join(study, "kb_1"), {1: [(0.0, 20, 1.0, 1e-18, 0.0, 0.0), (0.1, 21, 1.0, 1e-18, 0.0, 1e-18)]})
            with self.assertRaises(SystemExit) as e:
                s4.main(["--study", study, "--factors", "1"])
            self.assertIn("kb_1/cells.csv: cell 1: bending energy at the first sample is 0.0", str(e.exception))

    def test_bad_csv_names_the_file(self):
        with tempfile.TemporaryDirectory() as study:
            d = os.path.join(study, "kb_1")
            make_run(d, {1: [(0.0, 20, 1.0, 1e-18, 0.0)]})
            with open(os.path.join(d, "cells.csv"), "w") as f:
                f.write("time_ms,cell,x_um\n0,1,2\n")  # an older flowsolver's columns
            with self.assertRaises(SystemExit) as e:
                s4.main(["--study", study, "--factors", "1"])
            self.assertIn("kb_1/cells.csv line 1: no column DI", str(e.exception))


if __name__ == "__main__":
    unittest.main()
