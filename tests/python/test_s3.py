"""Tests of pipelines/s3/s3.py (issue #10, S3): the per-case summary and the report's files, on
synthetic run directories (cells.csv, scene.toml, done) as flowsolver and flow_run.sh write them."""
import csv
import math
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pipelines", "s3"))
import s3  # noqa: E402

HEADER = ("time_ms,cell,x_um,y_um,z_um,front_x_um,vx_m_per_s,vy_m_per_s,vz_m_per_s,DI,A_over_A0,V_over_Vrest,"
          "V_over_V0,wrong_side\n")


def make_run(study, l1, samples, throat=30.0, done=True, cells=1):
    """samples: (t, x, DI) of cell 1; a second cell with other values checks that only cell 1 counts."""
    d = os.path.join(study, f"l1_{s3.fmt(l1)}")
    os.makedirs(d)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write(f"[capillary]\nconstriction_x = {throat}\nlength = 57.2\n")
    with open(os.path.join(d, "cells.csv"), "w") as f:
        f.write("# flowsolver per-cell diagnostics; rbcflow 0.1.0 (git test)\n# cell 1 ...\n" + HEADER)
        for t, x, di in samples:
            f.write(f"{t},1,{x},0,0,{x + 4},0,0,0,{di},1,1,1,0\n")
            if cells > 1:
                f.write(f"{t},2,{x - 4},0,0,{x},0,0,0,{di + 5},1,1,1,0\n")
    if done:
        with open(os.path.join(d, "done"), "w") as f:
            f.write("finished\n")
    return d


class Report(unittest.TestCase):
    def test_summary_and_files(self):
        with tempfile.TemporaryDirectory() as study:
            # a DI peak of 1.8 at t = 0.2 ms, x = 25 (5 um before the throat); the run reaches 40 = 30 + 10
            make_run(study, 3.4, [(0.1 * k, 20 + 2.5 * k, 1.0 + 0.8 * math.exp(-((k - 2) ** 2))) for k in range(9)],
                     cells=2)
            make_run(study, 11.4, [(0.1 * k, 25 + 1.0 * k, 1.1) for k in range(5)])  # stopped short of 40
            s3.main(["--study", study, "--l1s", "3.4 11.4 19.4", "--past", "10", "--preset", "test"])
            for name in ("s3.csv", "s3.md", "s3_di.png"):
                self.assertTrue(os.path.getsize(os.path.join(study, name)) > 0, name)
            self.assertFalse([n for n in os.listdir(study) if ".tmp" in n])
            with open(os.path.join(study, "s3.md")) as f:
                md = f.read()
            self.assertIn("| 3.4 | done | 1.8000 | 0.2000 | -5.00 |", md)
            self.assertIn("| 11.4 | stopped at the time cap |", md)
            self.assertIn("| 19.4 | missing |", md)
            self.assertIn("rbcflow 0.1.0 (git test)", md)
            with open(os.path.join(study, "s3.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), 9 + 5)  # cell 2's samples are not cell 1's
            first = rows[0]
            self.assertEqual(first["l1_um"], "3.4")
            self.assertAlmostEqual(float(first["x_minus_throat_um"]), -10.0)

    def test_unstable_and_unfinished(self):
        with tempfile.TemporaryDirectory() as study:
            d = make_run(study, 3.4, [(0.0, 20, 1.0), (0.1, 21, 1.2)])
            with open(os.path.join(d, "done"), "w") as f:
                f.write("unstable\n")
            d2 = make_run(study, 11.4, [(0.0, 20, 1.0)], done=False)
            open(os.path.join(d2, "checkpoint.h5"), "w").close()
            s3.main(["--study", study, "--l1s", "3.4 11.4"])
            with open(os.path.join(study, "s3.md")) as f:
                md = f.read()
            self.assertIn("| 3.4 | unstable | 1.2000 |", md)
            self.assertIn("| 11.4 | unfinished |", md)

    def test_bad_scene_names_the_file(self):
        with tempfile.TemporaryDirectory() as study:
            d = make_run(study, 3.4, [(0.0, 20, 1.0)])
            with open(os.path.join(d, "scene.toml"), "w") as f:
                f.write("[capillary\n")
            with self.assertRaises(SystemExit) as e:
                s3.main(["--study", study, "--l1s", "3.4"])
            self.assertIn("scene.toml", str(e.exception))


if __name__ == "__main__":
    unittest.main()
