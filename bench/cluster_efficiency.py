#!/usr/bin/python3
"""How many of the pair loop's lanes do useful work, for today's lists and for cluster-pair schemes
(issue #12), on a real particle state (a flowsolver checkpoint).

The pair loop runs over each fluid particle's half list (partners j > i within the list radius
r_l = 2h + skin), padded to a whole number of 8 lanes. A cluster-pair scheme (GROMACS nbnxm) groups
particles into clusters of consecutive particles of one order and computes every i-cluster member
against every j-cluster member of the cluster pairs that hold at least one listed pair; it needs no
per-partner gather, but its lanes include every member pair of such a cluster pair. This script
counts, for one state:
  - today's lists: useful pairs / padded lanes, and gathered records per useful pair;
  - j-cluster pairs (ci x cj): useful pairs / lanes, for the checkpoint's order (the solver's cell
    sort) and for nbnxm's order (columns of a finer grid in x and y, each sorted along z);
  - i-clusters over the union of their members' half lists (one gather per union partner for all
    members, pairs with j <= i masked): useful pairs / lanes, and gathers per useful pair.
A pair is "useful" when it is within r_l (the list radius); the fraction of those within the
kernel's support 2h is printed too.

Usage: cluster_efficiency.py CHECKPOINT.h5
"""
import sys
import tomllib

import numpy as np
from scipy.spatial import cKDTree

WALL = 3  # Species::wall


def unique_pairs(x, lengths, periodic, r):
    """Pairs (a, b), a < b, of rows of x closer than r, with the minimum image along periodic axes
    (lengths: the box's edge lengths)."""
    x = np.asarray(x, float)
    lo = x.min(axis=0)
    span = x.max(axis=0) - lo
    # along a walled axis a box far larger than the positions' span makes cKDTree's periodic
    # wrap a no-op
    size = np.where(periodic, lengths, 4 * span + 4 * r + 1.0)
    shifted = np.where(periodic, np.mod(x - lo, size), x - lo + r)
    p = cKDTree(shifted, boxsize=size).query_pairs(r, output_type="ndarray")
    return np.sort(p, axis=1) if len(p) else p.reshape(0, 2)


def padded(counts, width=8):
    return ((np.asarray(counts) + width - 1) // width) * width


def list_efficiency(pairs, n):
    """Today's half lists (each particle's partners of larger index) padded to 8: useful pairs / lanes."""
    half = np.bincount(pairs[:, 0], minlength=n)
    lanes = padded(half).sum()
    return len(pairs) / lanes, lanes / len(pairs)


def cluster_pair_efficiency(pairs, rank, ci, cj):
    """j-cluster pairs of ci x cj members, clusters of consecutive ranks (rank[k]: the position of
    particle k in the cluster order): useful pairs / lanes, and cluster pairs per i-cluster."""
    a, b = rank[pairs[:, 0]], rank[pairs[:, 1]]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    nj = len(rank) // cj + 2
    blocks = np.unique((lo // ci) * nj + hi // cj)
    return len(pairs) / (len(blocks) * ci * cj), len(blocks) / (len(rank) / ci)


def union_efficiency(pairs, n, ci):
    """i-clusters of ci consecutive particles over the union of their members' half lists, padded
    to 8: useful pairs / lanes, and gathered records per useful pair."""
    u = np.unique((pairs[:, 0] // ci) * n + pairs[:, 1])
    cnt = padded(np.bincount(u // n, minlength=(n + ci - 1) // ci))
    return len(pairs) / (ci * cnt.sum()), cnt.sum() / len(pairs)


def column_order(x, cell):
    """nbnxm's order: columns of a grid of edge `cell` in x and y (x slowest), each sorted along z
    (clusters are cut from this order without padding each column to whole clusters)."""
    g = np.floor((x[:, :2] - x[:, :2].min(axis=0)) / cell).astype(int)
    return np.lexsort((x[:, 2], g[:, 1], g[:, 0]))


def rank_of(order):
    rank = np.empty(len(order), int)
    rank[order] = np.arange(len(order))
    return rank


def read_state(path):
    """From a flowsolver checkpoint (schema rbc-flow-checkpoint): the fluid particles' positions (in
    the stored order), the box's edge lengths and periodic axes, dp, h and the list skin (from the
    stored scene) and the version; exits with a message naming the file and what is missing or
    wrong."""
    import h5py
    try:
        with h5py.File(path, "r") as f:
            schema = f.attrs.get("schema")
            schema = schema.decode() if isinstance(schema, bytes) else schema
            if schema != "rbc-flow-checkpoint":
                sys.exit(f"{path}: not a flowsolver checkpoint (attribute schema is {schema!r})")
            P = f["particles"]
            x = np.stack([P["x"][:], P["y"][:], P["z"][:]], axis=1)
            fluid = P["species"][:] != WALL
            lengths = f["box/hi"][:] - f["box/lo"][:]
            periodic = f["box/periodic"][:].astype(bool)
            text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
            sph = tomllib.loads(text(f.attrs["scene"]))["sph"]
            version = text(f.attrs["version"])
            dp, h_factor, skin = float(sph["dp"]), float(sph["h_factor"]), float(sph["skin"])
    except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as e:
        sys.exit(f"{path}: cannot read the particle state: {e}")
    if not (x.ndim == 2 and len(fluid) == len(x) and np.all(np.isfinite(x)) and np.all(lengths > 0)
            and dp > 0 and h_factor > 0 and skin >= 0):
        sys.exit(f"{path}: positions, box or [sph] dp / h_factor / skin out of range")
    return x[fluid], lengths, periodic, dp, h_factor * dp, skin, version


def main(path):
    xf, lengths, periodic, dp, h, skin, version = read_state(path)
    r_list = (2 + skin) * h
    n = len(xf)
    pairs = unique_pairs(xf, lengths, periodic, r_list)
    d = xf[pairs[:, 0]] - xf[pairs[:, 1]]
    d -= np.where(periodic, lengths, 0) * np.round(d / np.where(periodic, lengths, np.inf))
    within = np.mean(np.einsum("ij,ij->i", d, d) < (2 * h) ** 2)
    print(f"{path} ({version}): {n} fluid particles, dp {dp} um, h {h:.4f} um, r_list {r_list:.4f} um")
    print(f"  pairs within r_list: {len(pairs)} ({2 * len(pairs) / n:.1f} per particle, full lists); "
          f"{100 * within:.1f} % of them within the support 2h")
    e, g = list_efficiency(pairs, n)
    print(f"  today's half lists padded to 8: lane efficiency {e:.3f}, gathered records per useful pair {g:.3f}")
    cell_rank = np.arange(n)  # the checkpoint's order is the solver's cell sort
    for name, rank in [("cell order (the solver's)", cell_rank)] + [
            (f"columns of {c:g} dp", rank_of(column_order(xf, c * dp))) for c in (1.0, 1.6)]:
        for ci, cj in ((4, 4), (4, 8)):
            e, per = cluster_pair_efficiency(pairs, rank, ci, cj)
            print(f"  j-cluster pairs {ci}x{cj}, {name}: lane efficiency {e:.3f}, {per:.1f} j-clusters per i-cluster")
    for ci in (2, 4, 8):
        e, g = union_efficiency(pairs, n, ci)
        print(f"  i-clusters of {ci} over their union (cell order): lane efficiency {e:.3f}, "
              f"gathered records per useful pair {g:.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
