#!/usr/bin/python3
"""S1 summary: the DI of one RBC in shear flow against the shear stress.

usage: s1_summary.py OUT_PREFIX RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a flowsolver output directory of one shear-channel run (its cells.h5 records
the shear stress and shear rate). Writes OUT_PREFIX.csv, OUT_PREFIX.md and OUT_PREFIX.png:
per shear stress the final strain, the DI at the end, and the mean / min / max of the DI over
the last unit of strain. A run counts as steady when the DI over that last unit of strain
varies by less than STEADY_RANGE of its mean (a tumbling cell never is).
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STEADY_RANGE = 0.02  # (max - min) / mean of DI over the last strain unit


def load(run_dir):
    with h5py.File(f"{run_dir}/cells.h5", "r") as f:
        if "shear_rate_per_s" not in f.attrs:
            sys.exit(f"{run_dir}/cells.h5: no shear_rate_per_s attribute: not a shear-channel run")
        rate = float(f.attrs["shear_rate_per_s"])
        tau = float(f.attrs["shear_stress_Pa"])
        version = f.attrs["version"]
        version = version.decode() if isinstance(version, bytes) else str(version)
        t = f["cells/time"][...]
        di = f["cells/DI"][...]
        cell = f["cells/cell"][...]
    sel = cell == 1
    strain = abs(rate) * t[sel] * 1e-3  # t in ms
    return dict(dir=run_dir, tau=tau, rate=rate, strain=strain, DI=di[sel], version=version)


def summarise(r):
    s, d = r["strain"], r["DI"]
    last = s >= s[-1] - 1.0
    mean, lo, hi = d[last].mean(), d[last].min(), d[last].max()
    return dict(tau=r["tau"], rate=r["rate"], strain_end=s[-1], DI_start=d[0], DI_end=d[-1], DI_mean=mean,
                DI_min=lo, DI_max=hi, steady=(hi - lo) / mean < STEADY_RANGE and s[-1] >= 1.0)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    prefix, dirs = sys.argv[1], sys.argv[2:]
    runs = sorted((load(d) for d in dirs), key=lambda r: r["tau"])
    rows = [summarise(r) for r in runs]
    versions = sorted({r["version"] for r in runs})
    cols = ["tau", "rate", "strain_end", "DI_start", "DI_end", "DI_mean", "DI_min", "DI_max", "steady"]
    head = ["tau_Pa", "shear_rate_per_s", "strain_end", "DI_start", "DI_end", "DI_mean_last_strain",
            "DI_min_last_strain", "DI_max_last_strain", "steady"]
    with open(f"{prefix}.csv", "w") as f:
        f.write(f"# S1 DI against shear stress; made by {', '.join(versions)} from {' '.join(dirs)}\n")
        f.write(f"# DI = extent along flow (x) / extent along the velocity gradient (y); steady: range over the "
                f"last strain unit < {STEADY_RANGE:.0%} of its mean\n")
        f.write(",".join(head) + "\n")
        for r in rows:
            f.write(",".join(("yes" if r[c] else "no") if c == "steady" else f"{r[c]:.6g}" for c in cols) + "\n")
    with open(f"{prefix}.md", "w") as f:
        f.write(f"S1: DI of one RBC in shear flow ({', '.join(versions)})\n\n")
        f.write("| tau (Pa) | shear rate (1/s) | strain | DI start | DI end | DI mean, last strain unit | range | steady |\n")
        f.write("|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['tau']:g} | {r['rate']:.4g} | {r['strain_end']:.2f} | {r['DI_start']:.3f} | {r['DI_end']:.3f} "
                    f"| {r['DI_mean']:.3f} | {r['DI_min']:.3f}-{r['DI_max']:.3f} | {'yes' if r['steady'] else 'no'} |\n")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    tau = np.array([r["tau"] for r in rows])
    mean = np.array([r["DI_mean"] for r in rows])
    err = np.array([[r["DI_mean"] - r["DI_min"] for r in rows], [r["DI_max"] - r["DI_mean"] for r in rows]])
    ax[0].errorbar(tau, mean, yerr=err, marker="o", capsize=3, label="mean over the last strain unit (bar: range)")
    ax[0].plot(tau, [r["DI_end"] for r in rows], "s", mfc="none", label="at the end")
    ax[0].set_xlabel("shear stress tau (Pa)")
    ax[0].set_ylabel("DI (extent x / extent y)")
    ax[0].set_title("S1: DI against shear stress")
    ax[0].legend(fontsize=8)
    for r in runs:
        ax[1].plot(r["strain"], r["DI"], label=f"tau = {r['tau']:g} Pa")
    ax[1].set_xlabel("strain (shear rate x time)")
    ax[1].set_ylabel("DI")
    ax[1].set_title("DI against strain")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{prefix}.png", dpi=120)
    print(open(f"{prefix}.md").read())


if __name__ == "__main__":
    main()
