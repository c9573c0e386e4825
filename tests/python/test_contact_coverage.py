"""Tests of scripts/contact_coverage.py (issue #9 finding): the farthest point of a triangle
from its nodes on analytic triangles, and the report on a membrane-like file."""
import math
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "contact_coverage.py")
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import contact_coverage  # noqa: E402


def icosahedron():
    t = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]])
    return v, f


class Coverage(unittest.TestCase):
    def test_acute_and_obtuse(self):
        # equilateral, edge 1: the circumcentre, 1/sqrt(3) from each node
        x = np.array([[0, 0, 0], [1, 0, 0], [0.5, math.sqrt(3) / 2, 0]], dtype=float)
        _, far = contact_coverage.coverage(x, np.array([[0, 1, 2]]))
        self.assertAlmostEqual(far[0], 1 / math.sqrt(3), places=12)
        # obtuse (120 degrees at the apex): the middle of the long edge, sqrt(3)/2 from its ends
        x = np.array([[0, 0, 0], [math.sqrt(3), 0, 0], [math.sqrt(3) / 2, 0.5, 0]], dtype=float)
        _, far = contact_coverage.coverage(x, np.array([[0, 1, 2]]))
        self.assertAlmostEqual(far[0], math.sqrt(3) / 2, places=12)

    def test_report_on_a_file(self):
        v, f = icosahedron()  # edge 2: every face's farthest point is 2 / sqrt(3) = 1.1547 from its nodes
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "ico.h5")
            with h5py.File(path, "w") as h:
                h["/mesh/positions"] = v
                h["/mesh/triangles"] = f
            out = subprocess.run([sys.executable, SCRIPT, path, "1.0", "1.1", "1.2"], capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn("max 1.155 um", out.stdout)
            self.assertIn("r_c = 1.1 dp = 1.100 um: 20 of 20 triangles", out.stdout)
            self.assertIn("r_c = 1.2 dp = 1.200 um: 0 of 20 triangles", out.stdout)
            bad = os.path.join(d, "bad.h5")
            with h5py.File(bad, "w") as h:
                h["/mesh/positions"] = v
            out = subprocess.run([sys.executable, SCRIPT, bad, "0.5"], capture_output=True, text=True)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("bad.h5: not a membrane file", out.stderr)


if __name__ == "__main__":
    unittest.main()
