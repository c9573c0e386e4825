#!/usr/bin/python3
"""Plot a shapegen cross-section profile (thickness against radius) and energy history.

Usage: plot_profile.py PROFILE_CSV ENERGY_CSV OUT_PNG
Writes the PNG atomically (temporary name, then rename).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    """CSV with '#' comment lines before a header line."""
    with open(path) as f:
        rows = [ln for ln in f if not ln.startswith("#")]
    return np.genfromtxt(rows, delimiter=",", names=True)


def read_profile(path):
    meta, label = {}, ""
    with open(path) as f:
        lines = f.readlines()
    for line in lines:
        if line.startswith("# ") and "=" in line:
            for tok in line[2:].split():
                k, v = tok.split("=", 1)
                meta[k] = v
        elif line.startswith("# "):
            label = line[2:].strip()
    return read_csv(path), meta, label


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    prof, energy, out = sys.argv[1:]
    d, meta, label = read_profile(prof)
    e = read_csv(energy)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    r = d["r_um"]
    ax.plot(r, d["top_um"], "C0-", label="upper face")
    ax.plot(r, d["bottom_um"], "C0-")
    ax.plot(-r, d["top_um"], "C0-")
    ax.plot(-r, d["bottom_um"], "C0-")
    ax.plot(r, d["thickness_um"], "C1--", label="thickness h(r)")
    ax.set_xlabel("radius r (µm)")
    ax.set_ylabel("height above rim mid-plane / thickness (µm)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    txt = (f"diameter {float(meta['diameter_um']):.3f} µm\n"
           f"max thickness {float(meta['max_thickness_um']):.3f} µm\n"
           f"centre thickness {float(meta['center_thickness_um']):.3f} µm\n"
           f"dimple depth {float(meta['dimple_top_um']):.3f} / {float(meta['dimple_bottom_um']):.3f} µm\n"
           f"biconcave: {meta['biconcave']}")
    ax.text(0.02, 0.98, txt, transform=ax.transAxes, va="top", fontsize=9,
            bbox=dict(facecolor="white", alpha=0.8))
    ax.set_title("Rest-shape cross-section", fontsize=10)

    terms = [n for n in e.dtype.names if n not in ("evaluation", "V_over_V0", "A_over_A0", "max_force")]
    for n in terms:
        y = np.abs(e[n])
        if np.any(y > 0):
            bx.loglog(e["evaluation"], np.maximum(y, 1e-30), label=n)
    bx.set_xlabel("evaluation")
    bx.set_ylabel("energy (J)")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    bx.set_title("Minimisation energy history", fontsize=10)
    fig.suptitle(label, fontsize=8)
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, out)


if __name__ == "__main__":
    main()
