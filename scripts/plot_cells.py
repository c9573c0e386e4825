#!/usr/bin/python3
"""Plot per-cell diagnostics of a flowsolver run: DI and mean axial velocity of each RBC
against time, with the times each crossed the narrowest section.

Usage: plot_cells.py RUN_DIR OUT_PNG
Reads RUN_DIR/cells.h5; writes the PNG atomically.
"""
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    run, out = sys.argv[1:]
    with h5py.File(os.path.join(run, "cells.h5"), "r") as f:
        g = f["cells"]
        t, cell, di, vx = (g[k][:] for k in ("time", "cell", "DI", "velocity_x"))
        tn = f["events/t_narrowest"][:]
        version = f.attrs["version"]
        version = version.decode() if isinstance(version, bytes) else version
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
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
