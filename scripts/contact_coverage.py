#!/usr/bin/python3
"""How much of a membrane the node-based contact force covers (README, Cells, issue #9).

    contact_coverage.py MEMBRANE.h5 DP_UM [R_C_OVER_DP ...]

The contact force acts between particles and membrane nodes within r_c. A point of a triangle
is covered when it lies within r_c of one of the triangle's nodes; the point farthest from all
three is the circumcentre of an acute triangle, else the middle of its longest edge. Prints the
edge lengths, that distance (the mesh's covering radius) and, for each r_c (default 0.5, 0.6,
0.75, 1 dp), how many triangles keep an uncovered patch.
"""
import sys

import h5py
import numpy as np


def coverage(x, tri):
    """(edge lengths, per triangle the distance of its farthest point from its three nodes)."""
    p0, p1, p2 = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
    a, b, c = (np.linalg.norm(p1 - p2, axis=1), np.linalg.norm(p2 - p0, axis=1), np.linalg.norm(p0 - p1, axis=1))
    area = 0.5 * np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
    if np.any(area <= 0):
        raise ValueError("degenerate triangles")
    acute = (a * a + b * b > c * c) & (b * b + c * c > a * a) & (c * c + a * a > b * b)
    far = np.where(acute, a * b * c / (4 * area), np.maximum(np.maximum(a, b), c) / 2)
    return np.concatenate([a, b, c]), far


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    path = sys.argv[1]
    try:
        dp = float(sys.argv[2])
        ranges = [float(r) for r in sys.argv[3:]] or [0.5, 0.6, 0.75, 1.0]
    except ValueError as e:
        sys.exit(f"contact_coverage: DP_UM and R_C_OVER_DP must be numbers ({e})")
    if not dp > 0:
        sys.exit("contact_coverage: DP_UM must be positive")
    try:
        with h5py.File(path, "r") as f:
            x = np.asarray(f["/mesh/positions"][()], dtype=float)
            tri = np.asarray(f["/mesh/triangles"][()], dtype=np.int64)
    except (OSError, KeyError) as e:
        sys.exit(f"contact_coverage: {path}: not a membrane file ({e})")
    if x.ndim != 2 or x.shape[1] != 3 or tri.ndim != 2 or tri.shape[1] != 3 or len(tri) == 0:
        sys.exit(f"contact_coverage: {path}: /mesh/positions must be N x 3 and /mesh/triangles M x 3")
    if tri.min() < 0 or tri.max() >= len(x):
        sys.exit(f"contact_coverage: {path}: a triangle refers to a node that does not exist")
    try:
        edges, far = coverage(x, tri)
    except ValueError as e:
        sys.exit(f"contact_coverage: {path}: {e}")
    print(f"{path}: {len(x)} nodes, {len(tri)} triangles; edges {edges.min():.3f} / {edges.mean():.3f} / "
          f"{edges.max():.3f} um (min / mean / max)")
    print(f"farthest point of a triangle from its nodes: mean {far.mean():.3f} um ({far.mean() / dp:.2f} dp), "
          f"max {far.max():.3f} um ({far.max() / dp:.2f} dp)")
    for r in ranges:
        print(f"r_c = {r:g} dp = {r * dp:.3f} um: {int((far > r * dp).sum())} of {len(tri)} triangles "
              f"have a patch the contact force does not reach")


if __name__ == "__main__":
    main()
