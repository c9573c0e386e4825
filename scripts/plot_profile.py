#!/usr/bin/python3
"""Plot a shapegen cross-section profile (thickness against radius) and energy history.

Usage: plot_profile.py PROFILE_CSV ENERGY_CSV OUT_PNG
Writes the PNG atomically (temporary name, then rename). A wrong argument count, a file that is
missing, lacks a column or a key of the profile's summary line, or has a row with too few fields
or a value that is not a finite number exits 2 with one line naming the file and the item; an
unwritable OUT_PNG exits 4.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

WHO = "plot_profile.py"
PROFILE = ["r_um", "top_um", "bottom_um", "thickness_um"]
META = ["diameter_um", "max_thickness_um", "center_thickness_um", "dimple_top_um", "dimple_bottom_um"]


def read_profile(path):
    """({column: array}, {key: value}, label) of shapegen's profile CSV: '# ' lines (a label, and
    one of key=value tokens), the header, the rows."""
    comments, _, _, cols = runs.table(path, WHO, PROFILE, "rest-shape profile")
    meta, label = {}, ""
    for n, line in enumerate(comments, start=1):
        if line.startswith("# ") and "=" in line:
            for tok in line[2:].split():
                if "=" not in tok:
                    raise SystemExit(f"{WHO}: {path} line {n}: expected key=value tokens, got '{tok}'")
                k, v = tok.split("=", 1)
                meta[k] = v
        elif line.startswith("# "):
            label = line[2:].strip()
    for k in META:
        try:
            x = float(meta.get(k, "nan"))
        except ValueError:
            x = float("nan")
        if not np.isfinite(x):
            raise SystemExit(f"{WHO}: {path}: summary line: {k}: expected a finite number, got "
                             + (f"'{meta[k]}'" if k in meta else "nothing (no such key)"))
        meta[k] = x
    if meta.get("biconcave") not in ("yes", "no"):
        raise SystemExit(f"{WHO}: {path}: summary line: biconcave: expected yes or no, got "
                         + (f"'{meta['biconcave']}'" if "biconcave" in meta else "nothing (no such key)"))
    if not cols["r_um"]:
        raise SystemExit(f"{WHO}: {path}: no rows")
    return {k: np.array(v) for k, v in cols.items()}, meta, label


def read_energy(path):
    """{column: array} of shapegen's energy history (every column a finite number)."""
    _, header, _, cols = runs.table(path, WHO, None, "energy history")
    if "evaluation" not in header:
        raise SystemExit(f"{WHO}: {path}: no column evaluation in the header")
    if not cols["evaluation"]:
        raise SystemExit(f"{WHO}: {path}: no rows")
    return {k: np.array(v) for k, v in cols.items()}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 3:
        raise SystemExit(f"{WHO}: expected PROFILE_CSV ENERGY_CSV OUT_PNG, got {len(argv)} argument(s)")
    prof, energy, out = argv
    d, meta, label = read_profile(prof)
    e = read_energy(energy)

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
    txt = (f"diameter {meta['diameter_um']:.3f} µm\n"
           f"max thickness {meta['max_thickness_um']:.3f} µm\n"
           f"centre thickness {meta['center_thickness_um']:.3f} µm\n"
           f"dimple depth {meta['dimple_top_um']:.3f} / {meta['dimple_bottom_um']:.3f} µm\n"
           f"biconcave: {meta['biconcave']}")
    ax.text(0.02, 0.98, txt, transform=ax.transAxes, va="top", fontsize=9,
            bbox=dict(facecolor="white", alpha=0.8))
    ax.set_title("Rest-shape cross-section", fontsize=10)

    terms = [n for n in e if n not in ("evaluation", "V_over_V0", "A_over_A0", "max_force")]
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
    runs.save_figure(fig, out, 120, WHO)


if __name__ == "__main__":
    runs.cli(main)
