"""Tests of scripts/bending_modes.py (issue #10, the S4 finding): the signed edge angles, E_b/K_b,
the discrete Helfrich energy and the node cancellation index against exact values on small meshes."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np
from scipy.spatial import ConvexHull

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import bending_modes as bm  # noqa: E402


def sphere(n=600, r=3.0):
    """A triangulated sphere (Fibonacci points, convex hull), triangles wound outward."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = math.pi * (1 + 5 ** 0.5) * k
    x = r * np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], axis=1)
    tris = ConvexHull(x).simplices.copy()
    nrm = np.cross(x[tris[:, 1]] - x[tris[:, 0]], x[tris[:, 2]] - x[tris[:, 0]])
    inward = np.einsum("ij,ij->i", nrm, x[tris].mean(axis=1)) < 0
    tris[inward] = tris[inward][:, [0, 2, 1]]
    return x, tris


def fan(h):
    """A hexagon of six triangles round node 0, ring node k at height h_k."""
    ring = [(math.cos(k * math.pi / 3), math.sin(k * math.pi / 3), h[k]) for k in range(6)]
    x = np.array([(0.0, 0.0, 0.0)] + ring)
    tris = np.array([(0, 1 + k, 1 + (k + 1) % 6) for k in range(6)])
    return x, tris


class Measures(unittest.TestCase):
    def test_sphere(self):
        x, tris = sphere()
        table = bm.edge_table(tris)
        self.assertEqual(len(table[0]), 3 * len(x) - 6)  # a closed mesh: every edge has two triangles
        theta, _ = bm.signed_angles(x, tris, table)
        self.assertTrue(np.all(theta > 0))  # convex everywhere
        m = bm.measures(x, 1.7 * x, tris)  # a scaled copy: every angle the same
        self.assertLess(m["Eb/Kb"], 1e-20)
        self.assertAlmostEqual(m["EH/kappa"] / (8 * math.pi), 1.0, delta=0.02)  # (kappa/2) (2/R)^2 4 pi R^2
        self.assertAlmostEqual(bm.measures(x, x, tris)["EH/kappa"], m["EH/kappa"], places=9)  # scale-free
        y = bm.taubin(x, tris, 20)
        r = np.linalg.norm(y, axis=1)
        self.assertLess(np.ptp(r) / r.mean(), 0.01)  # smoothing keeps the sphere
        self.assertGreater(r.mean(), 0.97 * 3.0)

    def test_hinge(self):
        # two unit right triangles on the edge (0,0,0)-(1,0,0), flat at rest, folded by phi
        phi = 0.7
        rest = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0)], float)
        down = rest.copy()
        down[3] = (0, -math.cos(phi), -math.sin(phi))  # the 2nd triangle bends away from the 1st's normal (+z)
        tris = np.array([(0, 1, 2), (1, 0, 3)])
        theta, length = bm.signed_angles(down, tris, bm.edge_table(tris))
        self.assertAlmostEqual(theta[0], phi)  # convex
        self.assertAlmostEqual(length[0], 1.0)
        up = down * np.array([1, 1, -1])
        self.assertAlmostEqual(bm.signed_angles(up, tris, bm.edge_table(tris))[0][0], -phi)  # concave
        m = bm.measures(rest, down, tris)
        self.assertAlmostEqual(m["Eb/Kb"], 0.5 * math.tan(phi / 2) ** 2)
        self.assertEqual(m["cancel"], 1.0)
        self.assertEqual(m[">60deg"], 0)
        m = bm.measures(rest, down, tris, big=0.5)
        self.assertEqual((m[">60deg"], m["convex"], m["concave"]), (1, 1, 0))
        self.assertAlmostEqual(m["rest angle"], 0.0)

    def test_cancellation(self):
        flat, tris = fan([0.0] * 6)
        cone, _ = fan([0.3] * 6)  # every spoke bends the same way: nothing cancels
        self.assertAlmostEqual(bm.measures(flat, cone, tris)["cancel"], 1.0)
        saddle, _ = fan([0.3, -0.3] * 3)  # the spokes alternate: they cancel at node 0, not at the ring nodes
        m = bm.measures(flat, saddle, tris)
        self.assertAlmostEqual(m["cancel"], 0.5)  # numerator 6 |L dtheta| (ring), denominator 12
        self.assertGreater(m["Eb/Kb"], 0)
        m = bm.measures(flat, saddle, tris, big=0.1)  # three ridges, three valleys, all spokes of the hexagon
        self.assertEqual((m[">60deg"], m["convex"], m["concave"]), (6, 3, 3))
        self.assertAlmostEqual(m["rest radius"], 0.5)  # spoke midpoints at 0.5 from the hexagon's axis, ring at 1
        m = bm.measures(flat, cone, tris, big=0.1)  # the ring raised on the side the normals point to: a bowl
        self.assertEqual((m["convex"], m["concave"]), (0, 6))

    def test_bad_file(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(SystemExit) as e:
                bm.main([d, "3"])
            self.assertIn("cells_000000.vtp: no such file", str(e.exception))
            with open(os.path.join(d, "cells_000000.vtp"), "w") as f:
                f.write("<VTKFile>not a poly data file")
            with self.assertRaises(SystemExit) as e:
                bm.main([d, "3"])
            self.assertIn("no membrane points with point data cell_id", str(e.exception))


if __name__ == "__main__":
    unittest.main()
