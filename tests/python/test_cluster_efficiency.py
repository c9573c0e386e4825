"""Tests of bench/cluster_efficiency.py (issue #12): the pair search against lattice counts, and the
lane counts of today's lists and of the cluster schemes on a chain, counted by hand."""
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import cluster_efficiency as ce  # noqa: E402


def lattice(n):
    g = np.arange(n, dtype=float)
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)


class Pairs(unittest.TestCase):
    def test_periodic_lattice_has_six_neighbours_each(self):
        n = 6
        p = ce.unique_pairs(lattice(n), np.array([n, n, n], float), np.array([True, True, True]), 1.2)
        self.assertEqual(len(p), 3 * n**3)
        self.assertTrue(np.all(np.bincount(p.ravel(), minlength=n**3) == 6))
        self.assertTrue(np.all(p[:, 0] < p[:, 1]))

    def test_walled_axes_do_not_wrap(self):
        n = 5
        # periodic along x only: 3 n^3 pairs less the missing y and z wraps (n^2 each)
        p = ce.unique_pairs(lattice(n), np.array([n, n, n], float), np.array([True, False, False]), 1.2)
        self.assertEqual(len(p), 3 * n**3 - 2 * n**2)
        p = ce.unique_pairs(lattice(n), np.array([n, n, n], float), np.array([False, False, False]), 1.2)
        self.assertEqual(len(p), 3 * n**2 * (n - 1))


class Lanes(unittest.TestCase):
    # a chain of 16 particles, spacing 1, r 1.2: the pairs (k, k + 1), k = 0..14
    n = 16
    pairs = np.array([[k, k + 1] for k in range(15)])

    def test_todays_lists(self):
        # particles 0..14 have one partner each, padded to 8 lanes
        e, g = ce.list_efficiency(self.pairs, self.n)
        self.assertAlmostEqual(e, 15 / 120)
        self.assertAlmostEqual(g, 120 / 15)

    def test_cluster_pairs(self):
        # clusters of 4: blocks (0,0) (0,1) (1,1) (1,2) (2,2) (2,3) (3,3), 16 lanes each
        e, per = ce.cluster_pair_efficiency(self.pairs, np.arange(self.n), 4, 4)
        self.assertAlmostEqual(e, 15 / (7 * 16))
        self.assertAlmostEqual(per, 7 / 4)
        # a reversed order holds the same blocks
        e2, _ = ce.cluster_pair_efficiency(self.pairs, np.arange(self.n)[::-1].copy(), 4, 4)
        self.assertAlmostEqual(e2, e)

    def test_union_of_an_i_cluster(self):
        # clusters {2c, 2c+1}: partners {2c+1, 2c+2} (the last: {15}), each padded to 8, 2 members
        e, g = ce.union_efficiency(self.pairs, self.n, 2)
        self.assertAlmostEqual(e, 15 / (2 * 8 * 8))
        self.assertAlmostEqual(g, 64 / 15)


class ColumnOrder(unittest.TestCase):
    def test_columns_in_x_and_y_each_sorted_along_z(self):
        # four columns of edge 1 (x in [0, 1) or [1, 2), y in [0, 1) or [1, 2)), z shuffled
        x = np.array([[1.5, 0.2, 3.0], [0.5, 0.2, 2.0], [1.5, 0.2, 1.0], [0.5, 1.7, 0.0],
                      [0.5, 0.2, 5.0], [1.5, 1.7, 4.0]])
        order = ce.column_order(x, 1.0)
        # x slowest, then y, each column along z: (x0, y0) z 2, 5; (x0, y1) z 0; (x1, y0) z 1, 3;
        # (x1, y1) z 4 (a grid of cells in z as well would put z 0 first)
        np.testing.assert_array_equal(order, [1, 4, 3, 2, 0, 5])
        np.testing.assert_array_equal(ce.rank_of(order)[order], np.arange(6))


class BadInput(unittest.TestCase):
    def test_a_file_that_is_not_a_checkpoint_names_itself(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "not_a_checkpoint.h5")
            with open(path, "w") as f:
                f.write("text\n")
            with self.assertRaises(SystemExit) as e:
                ce.read_state(path)
            self.assertIn(path, str(e.exception))
            import h5py
            with h5py.File(path, "w") as f:  # HDF5, but not flowsolver's checkpoint schema
                f.attrs["schema"] = "rbc-membrane"
            with self.assertRaises(SystemExit) as e:
                ce.read_state(path)
            self.assertIn("not a flowsolver checkpoint", str(e.exception))


if __name__ == "__main__":
    unittest.main()
