#!/usr/bin/python3
"""Where a cell's bending measures come from: per-edge angle changes against the rest shape.

  bending_modes.py RUN_DIR FRAME [FRAME ...] [--cell 1] [--smooth "0 5 20"]

Reads RUN_DIR/cells_000000.vtp (the rest shapes at t = 0) and RUN_DIR/cells_<FRAME>.vtp
(flowsolver's membranes, point data `cell_id`) and prints, for the membrane of --cell:
  Eb/Kb       MODEL.md's E_b/K_b = 1/2 sum_edges L tan^2((theta - theta_rest)/2), um (cells.csv's
              Eb_over_Kb_um at that time, to the VTK file's float precision)
  EH/kappa    the discrete Helfrich bending energy over kappa, sum_nodes (sum_edges L theta)^2 / (8 A_i)
              (MODEL.md's helfrich form; E_bending_J / kappa in cells.csv for a helfrich membrane)
  cancel      sum_nodes |sum_edges L dtheta| / sum_nodes sum_edges L |dtheta|: 1 when every edge angle at
              a node changes the same way, near 0 when the changes cancel in the node's sum (changes the
              Helfrich form, which sees only that sum, does not resist)
  >60deg      the number of edges whose angle changed by more than 60 degrees: how many of them turned
              more convex and more concave, their mean angle at rest (deg), and their mean distance at rest
              from the rest shape's symmetry axis (its axis of the largest moment of inertia) over the
              largest such distance
  top10%      the share of Eb/Kb carried by the 10 % of edges that carry most
  smooth k    Eb/Kb after k Taubin smoothing passes (lambda 0.5, mu -0.53) of both the rest and the
              deformed mesh: what is left once mesh-scale roughness is smoothed away

Theta is the signed angle between the outward normals of the two triangles of an edge, positive
where the surface is convex (MODEL.md §1). Used for the S4 finding in README (S4, "E_b/K_b against
the factor").
"""
import argparse
import math
import os
import sys

import numpy as np

WHO = "bending_modes.py"


def edge_table(tris):
    """(edges (E, 2), the two triangles of each edge (E, 2), the far vertex of the 2nd triangle (E,)).
    Edges with one triangle (an open mesh's boundary) are left out; more than two is an error."""
    tris = np.asarray(tris)
    half = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    owner = np.tile(np.arange(len(tris)), 3)
    far = np.concatenate([tris[:, 2], tris[:, 0], tris[:, 1]])
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, owner, far = key[order], owner[order], far[order]
    same = np.all(key[1:] == key[:-1], axis=1)
    if np.any(same[1:] & same[:-1]):
        raise ValueError("an edge is shared by more than two triangles")
    i = np.nonzero(same)[0]
    return key[i], np.stack([owner[i], owner[i + 1]], axis=1), far[i + 1]


def _cross(x, tris):
    """Per triangle (p1 - p0) x (p2 - p0): the outward normal times twice the area."""
    return np.cross(x[tris[:, 1]] - x[tris[:, 0]], x[tris[:, 2]] - x[tris[:, 0]])


def signed_angles(x, tris, table):
    """(theta (E,), edge length (E,)): the angle between the two triangles' outward normals, > 0 where
    convex; the triangles are taken to be wound outward (counter-clockwise seen from outside)."""
    x = np.asarray(x, float)
    tris = np.asarray(tris)
    edges, pair, far = table
    n = _cross(x, tris)
    n /= np.linalg.norm(n, axis=1)[:, None]
    n1, n2 = n[pair[:, 0]], n[pair[:, 1]]
    angle = np.arctan2(np.linalg.norm(np.cross(n1, n2), axis=1), np.einsum("ij,ij->i", n1, n2))
    below = np.einsum("ij,ij->i", n1, x[far] - x[edges[:, 0]]) < 0  # the 2nd triangle bends away: convex
    return np.where(below, angle, -angle), np.linalg.norm(x[edges[:, 1]] - x[edges[:, 0]], axis=1)


def measures(x_rest, x, tris, big=math.pi / 3):
    """The dict of the measures of the module docstring (without the smoothing); `big`: the angle
    change (rad) above which an edge counts in >60deg and the entries after it."""
    tris = np.asarray(tris)
    x = np.asarray(x, float)
    xr = np.asarray(x_rest, float)
    table = edge_table(tris)
    th0, _ = signed_angles(xr, tris, table)
    th, length = signed_angles(x, tris, table)
    d = th - th0
    per_edge = 0.5 * length * np.tan(d / 2) ** 2
    edges = table[0]
    n = len(x)
    signed = np.zeros(n)
    absolute = np.zeros(n)
    total = np.zeros(n)
    for k in (0, 1):
        np.add.at(signed, edges[:, k], length * d)
        np.add.at(absolute, edges[:, k], length * np.abs(d))
        np.add.at(total, edges[:, k], length * th)
    area = 0.5 * np.linalg.norm(_cross(x, tris), axis=1)
    node_area = np.zeros(n)
    np.add.at(node_area, tris.ravel(), np.repeat(area / 3, 3))
    used = node_area > 0
    # where the edges that turned most sit on the rest shape: distance from its symmetry axis
    used_nodes = np.unique(tris)
    centre = xr[used_nodes].mean(axis=0)
    q = xr[used_nodes] - centre
    inertia = np.eye(3) * np.sum(q * q) - q.T @ q
    axis = np.linalg.eigh(inertia)[1][:, -1]  # the largest moment: a disc's symmetry axis
    radial = lambda p: np.linalg.norm((p - centre) - np.outer((p - centre) @ axis, axis), axis=1)
    mid_r = radial(0.5 * (xr[edges[:, 0]] + xr[edges[:, 1]]))
    turned = np.abs(d) > big
    eb = per_edge.sum()
    top = np.sort(per_edge)[::-1][: max(1, len(per_edge) // 10)].sum()
    return {"Eb/Kb": eb,
            "EH/kappa": float(np.sum(total[used] ** 2 / (8 * node_area[used]))),
            "cancel": float(np.abs(signed).sum() / absolute.sum()) if absolute.sum() > 0 else float("nan"),
            ">60deg": int(np.sum(turned)),
            "convex": int(np.sum(turned & (d > 0))),
            "concave": int(np.sum(turned & (d < 0))),
            "rest angle": float(np.degrees(np.mean(th0[turned]))) if turned.any() else float("nan"),
            "rest radius": float(np.mean(mid_r[turned]) / radial(xr[used_nodes]).max()) if turned.any() else float("nan"),
            "top10%": float(top / eb) if eb > 0 else float("nan")}


def taubin(x, tris, passes, lam=0.5, mu=-0.53):
    """x after `passes` Taubin passes (umbrella operator, a lambda then a mu step each)."""
    x = np.asarray(x, float).copy()
    if passes == 0:
        return x
    e = edge_table(tris)[0]
    n = len(x)
    deg = np.zeros(n)
    np.add.at(deg, e.ravel(), 1)
    deg[deg == 0] = 1
    for _ in range(passes):
        for f in (lam, mu):
            s = np.zeros_like(x)
            np.add.at(s, e[:, 0], x[e[:, 1]])
            np.add.at(s, e[:, 1], x[e[:, 0]])
            x = x + f * (s / deg[:, None] - x)
    return x


def load_cell(path, cell):
    """(points, triangles) of one membrane of a cells_NNNNNN.vtp."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    if not os.path.isfile(path):
        sys.exit(f"{WHO}: {path}: no such file")
    vtk.vtkObject.GlobalWarningDisplayOff()  # a bad file gets the message below, not VTK's parser log
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    p = r.GetOutput()
    ids = p.GetPointData().GetArray("cell_id") if p.GetPointData() else None
    if p.GetNumberOfPoints() == 0 or ids is None:
        sys.exit(f"{WHO}: {path}: no membrane points with point data cell_id (not a flowsolver cells_*.vtp?)")
    x = vtk_to_numpy(p.GetPoints().GetData()).astype(float)
    c = vtk_to_numpy(ids)
    tris = vtk_to_numpy(p.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    tris = tris[np.all(c[tris] == cell, axis=1)]
    if len(tris) == 0:
        sys.exit(f"{WHO}: {path}: no triangles of cell {cell}")
    return x, tris


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("frames", nargs="+", type=int)
    ap.add_argument("--cell", type=int, default=1)
    ap.add_argument("--smooth", default="0 5 20")
    a = ap.parse_args(argv)
    passes = [int(k) for k in a.smooth.split()]
    x0, tris = load_cell(os.path.join(a.run, "cells_000000.vtp"), a.cell)
    print(f"run {a.run}, cell {a.cell}; " + ", ".join(f"smooth {k}" for k in passes) + ": Eb/Kb after k passes")
    for f in a.frames:
        x, t2 = load_cell(os.path.join(a.run, f"cells_{f:06d}.vtp"), a.cell)
        if t2.shape != tris.shape or np.any(t2 != tris):
            sys.exit(f"{WHO}: cells_{f:06d}.vtp: cell {a.cell}'s triangles differ from cells_000000.vtp's")
        m = measures(x0, x, tris)
        sm = [measures(taubin(x0, tris, k), taubin(x, tris, k), tris)["Eb/Kb"] for k in passes]
        print(f"frame {f}: Eb/Kb {m['Eb/Kb']:.2f} um, EH/kappa {m['EH/kappa']:.2f}, cancel {m['cancel']:.3f}, "
              f">60deg {m['>60deg']} ({m['convex']} more convex, {m['concave']} more concave; at rest "
              f"{m['rest angle']:.0f} deg, {m['rest radius']:.2f} of the largest distance from the axis), "
              f"top10% {100 * m['top10%']:.0f} %, "
              + ", ".join(f"smooth {k} {v:.2f}" for k, v in zip(passes, sm)))


if __name__ == "__main__":
    main()
