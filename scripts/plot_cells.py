#!/usr/bin/python3
"""Plot per-cell diagnostics of a flowsolver run: DI and mean axial velocity of each RBC
against time, with the times each crossed the narrowest section.

Usage: plot_cells.py RUN_DIR OUT_PNG
Reads RUN_DIR/cells.h5; writes the PNG atomically. A wrong argument count or a cells.h5 that is
missing, not HDF5, truncated, lacks a dataset, holds NaN, columns of unequal length or fewer
event times than cells exits 2 with one line naming the file and the dataset; an unwritable
OUT_PNG exits 4.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

WHO = "plot_cells.py"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        raise SystemExit(f"{WHO}: expected RUN_DIR OUT_PNG, got {len(argv)} argument(s) "
                         "(usage: plot_cells.py RUN_DIR OUT_PNG)")
    run, out = argv
    path = os.path.join(run, "cells.h5")
    with runs.h5_file(path, WHO) as f:
        t = runs.h5_dataset(f, "cells/time", path, WHO)
        cell, di, vx = (runs.h5_dataset(f, f"cells/{k}", path, WHO, t.size) for k in ("cell", "DI", "velocity_x"))
        # -1 where a cell has not crossed; finite either way
        tn = runs.h5_dataset(f, "events/t_narrowest", path, WHO)
        version = runs.h5_text(f, "version", path, WHO)
    if t.size == 0:
        raise SystemExit(f"{WHO}: {path}: dataset cells/time: no samples")
    if np.any(cell != np.round(cell)) or cell.min() < 1:
        raise SystemExit(f"{WHO}: {path}: dataset cells/cell: expected whole numbers >= 1")
    if tn.size < int(cell.max()):
        raise SystemExit(f"{WHO}: {path}: dataset events/t_narrowest: {tn.size} values, expected one per cell "
                         f"({int(cell.max())})")
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    for c in np.unique(cell).astype(int):
        m = cell == c
        a.plot(t[m], di[m], label=f"RBC {c}")
        b.plot(t[m], vx[m] * 1e3, label=f"RBC {c}")
        if tn[c - 1] >= 0:
            for ax in (a, b):
                ax.axvline(tn[c - 1], color=ax.lines[-1].get_color(), ls=":", lw=0.8)
    a.set_xlabel("time (ms)")
    a.set_ylabel("DI (axial / largest transverse extent)")
    b.set_xlabel("time (ms)")
    b.set_ylabel("mean axial velocity (mm/s)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{run}: dotted lines = crossing of the narrowest section; {version}", fontsize=8)
    fig.tight_layout()
    runs.save_figure(fig, out, 110, WHO)


if __name__ == "__main__":
    runs.cli(main)
