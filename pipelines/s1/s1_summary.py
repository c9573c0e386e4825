#!/usr/bin/python3
"""S1 summary: the DI of one RBC in shear flow against the shear stress.

usage: s1_summary.py OUT_PREFIX RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a flowsolver output directory of one shear-channel run (its cells.h5 records
the shear stress and shear rate). Writes OUT_PREFIX.csv, OUT_PREFIX.md and OUT_PREFIX.png:
per shear stress the final strain, the DI at the end, and the mean / min / max of the DI over
the last unit of strain; and, for runs made since flowsolver measures them, the tank-treading
measures over the last two periods (L/W seen along y, inclination, f / shear rate) with the
run's steady verdict (run.stop_when = tank_treading_steady). Each run's viscosity ratio lambda
and capillary number Ca come from its scene.toml and the membrane file it names (s1_case.py);
where they are known, OUT_PREFIX_ca.png plots the measures against Ca, one curve per lambda. A run counts as steady when the DI over that last unit of strain
varies by less than STEADY_RANGE of its mean (a tumbling cell never is).

Bad input exits 2 with one line naming the file and the item, and writes nothing: a wrong
argument count; a RUN_DIR that is missing, named twice or unstable (its `done`); a
cells.h5 that is missing, not HDF5 or truncated, lacks an attribute or a dataset, holds a value
that is not finite or columns of unequal length, or has no samples of cell 1; two runs at one
shear stress. An output that cannot be written exits 4.
"""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py
import runs  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import s1_case  # noqa: E402

WHO = "s1_summary.py"
STEADY_RANGE = 0.02  # (max - min) / mean of DI over the last strain unit


def load(run_dir):
    if not os.path.isdir(run_dir):
        raise SystemExit(f"{WHO}: {run_dir}: no such run directory")
    if runs.state(run_dir, WHO) == "unstable":  # flow_run.sh's `done`; a plain flowsolver directory has none
        raise SystemExit(f"{WHO}: {run_dir}/done: the run went unstable: expected a finished run")
    path = os.path.join(run_dir, "cells.h5")
    with runs.h5_file(path, WHO) as f:
        if "shear_rate_per_s" not in f.attrs:
            raise SystemExit(f"{WHO}: {path}: no attribute shear_rate_per_s: not a shear-channel run")
        rate = runs.h5_number(f, "shear_rate_per_s", path, WHO)
        tau = runs.h5_number(f, "shear_stress_Pa", path, WHO)
        version = runs.h5_text(f, "version", path, WHO)
        tt = None  # the tank-treading verdict of runs made since it exists (cells.h5 /events)
        ev = f.get("events")
        if ev is not None and "tank_treading_verdict" in ev.attrs:
            tt = dict(verdict=runs.h5_text(ev, "tank_treading_verdict", path, WHO),
                      steady=runs.h5_number(ev, "tank_treading_steady", path, WHO, "events") == 1,
                      periods=runs.h5_number(ev, "tank_treading_periods", path, WHO, "events"),
                      rate=runs.h5_number(ev, "tank_treading_rate_rad_per_ms", path, WHO, "events"),
                      lw=runs.h5_number(ev, "L_over_W_xz_mean", path, WHO, "events"),
                      inclination=runs.h5_number(ev, "inclination_xy_deg_mean", path, WHO, "events"))
        t = runs.h5_dataset(f, "cells/time", path, WHO)
        di = runs.h5_dataset(f, "cells/DI", path, WHO, t.size)
        cell = runs.h5_dataset(f, "cells/cell", path, WHO, t.size)
    sel = cell == 1
    if not sel.any():
        raise SystemExit(f"{WHO}: {path}: dataset cells/cell: no samples of cell 1")
    if np.any(np.diff(t[sel]) <= 0):
        raise SystemExit(f"{WHO}: {path}: dataset cells/time: cell 1's times do not increase")
    if np.any(di[sel] <= 0):
        raise SystemExit(f"{WHO}: {path}: dataset cells/DI: values <= 0, expected a positive extent ratio")
    strain = abs(rate) * t[sel] * 1e-3  # t in ms
    lam, ca = case_of(run_dir, tau)
    return dict(dir=run_dir, path=path, tau=tau, rate=rate, strain=strain, DI=di[sel], version=version, tt=tt,
                lam=lam, ca=ca)


def case_of(run_dir, tau):
    """(lambda, Ca) of a run from its scene.toml: lambda = eta_i / eta_o, Ca = tau R / mu with mu and
    R of the membrane file it names (s1_case.py); nan where the scene or the file is not there
    (a run directory without its scene: the synthetic ones of the tests)."""
    if not os.path.isfile(os.path.join(run_dir, "scene.toml")):
        return float("nan"), float("nan")
    sc = runs.scene(run_dir, WHO)
    lam = (runs.scene_value(sc, "fluid.cytoplasm_viscosity", run_dir, WHO) /
           runs.scene_value(sc, "fluid.plasma_viscosity", run_dir, WHO))
    mfile = sc.get("cells", {}).get("membrane_file", "")
    if not isinstance(mfile, str) or not os.path.isfile(mfile):
        return lam, float("nan")
    mu, R = s1_case.membrane(mfile)
    return lam, tau * R * 1e-6 / mu


def summarise(r):
    s, d = r["strain"], r["DI"]
    last = s >= s[-1] - 1.0
    mean, lo, hi = d[last].mean(), d[last].min(), d[last].max()
    out = dict(tau=r["tau"], rate=r["rate"], strain_end=s[-1], DI_start=d[0], DI_end=d[-1], DI_mean=mean,
               DI_min=lo, DI_max=hi, steady=(hi - lo) / mean < STEADY_RANGE and s[-1] >= 1.0)
    tt = r["tt"]
    # the tank-treading measures over the last two periods (flowsolver's verdict): L/W seen along
    # y, the shear-plane inclination, and the frequency over the shear rate, f / gamma-dot =
    # |rate| / (2 pi gamma-dot); nan for runs made before them
    out.update(lam=r["lam"], ca=r["ca"])
    out.update(LW=tt["lw"] if tt else float("nan"), theta=tt["inclination"] if tt else float("nan"),
               f_over_rate=abs(tt["rate"]) / (2 * np.pi * abs(r["rate"]) * 1e-3) if tt else float("nan"),
               periods=tt["periods"] if tt else float("nan"),
               tt_verdict=("steady" if tt["steady"] else tt["verdict"]) if tt else "not measured (earlier version)")
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        raise SystemExit(f"{WHO}: expected OUT_PREFIX RUN_DIR [RUN_DIR ...], got {len(argv)} argument(s) "
                         "(usage: s1_summary.py OUT_PREFIX RUN_DIR [RUN_DIR ...])")
    prefix, dirs = argv[0], argv[1:]
    seen = {}
    for d in dirs:
        key = os.path.realpath(d)
        if key in seen:
            raise SystemExit(f"{WHO}: {d}: the run directory {seen[key]} again: each run once")
        seen[key] = d
    runs_ = [load(d) for d in dirs]
    by_tau = {}
    for r in runs_:
        key = (runs.fmt(r["tau"]), "nan" if math.isnan(r["lam"]) else runs.fmt(round(r["lam"], 9)))
        if key in by_tau:
            raise SystemExit(f"{WHO}: {r['path']}: shear_stress_Pa {key[0]}, as {by_tau[key]['path']}: two runs at one "
                             "shear stress and viscosity ratio; give one")
        by_tau[key] = r
    runs_ = sorted(runs_, key=lambda r: (r["lam"] if not math.isnan(r["lam"]) else 0.0, r["tau"]))
    rows = [summarise(r) for r in runs_]
    versions = sorted({r["version"] for r in runs_})
    cols = ["tau", "ca", "lam", "rate", "strain_end", "DI_start", "DI_end", "DI_mean", "DI_min", "DI_max", "steady", "LW", "theta",
            "f_over_rate", "periods", "tt_verdict"]
    head = ["tau_Pa", "Ca", "lambda", "shear_rate_per_s", "strain_end", "DI_start", "DI_end", "DI_mean_last_strain",
            "DI_min_last_strain", "DI_max_last_strain", "steady", "L_over_W_xz", "inclination_deg",
            "f_over_shear_rate", "tt_periods", "tank_treading"]
    csv_lines = [f"# S1 DI against shear stress; made by {', '.join(versions)} from {' '.join(dirs)}",
                 f"# DI = extent along flow (x) / extent along the velocity gradient (y); steady: range over the "
                 f"last strain unit < {STEADY_RANGE:.0%} of its mean", ",".join(head)]
    for r in rows:
        csv_lines.append(",".join(("yes" if r[c] else "no") if c == "steady" else
                                  ('"' + r[c].replace('"', "'") + '"') if c == "tt_verdict" else f"{r[c]:.6g}"
                                  for c in cols))
    md = [f"S1: DI of one RBC in shear flow ({', '.join(versions)})", "",
          "| tau (Pa) | Ca | lambda | shear rate (1/s) | strain | DI start | DI end | DI mean, last strain unit | range "
          "| steady | L/W (x-z) | inclination (deg) | f / shear rate | periods | tank-treading |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['tau']:g} | {r['ca']:.3g} | {r['lam']:.3g} | {r['rate']:.4g} | {r['strain_end']:.2f} | {r['DI_start']:.3f} | {r['DI_end']:.3f} "
                  f"| {r['DI_mean']:.3f} | {r['DI_min']:.3f}-{r['DI_max']:.3f} | {'yes' if r['steady'] else 'no'} "
                  f"| {r['LW']:.3f} | {r['theta']:.2f} | {r['f_over_rate']:.4f} | {r['periods']:.2f} | {r['tt_verdict']} |")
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
    for r in runs_:
        ax[1].plot(r["strain"], r["DI"], label=f"tau = {r['tau']:g} Pa")
    ax[1].set_xlabel("strain (shear rate x time)")
    ax[1].set_ylabel("DI")
    ax[1].set_title("DI against strain")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    # by capillary number (runs with their scene and membrane file): L/W, inclination and f / shear
    # rate against Ca, one curve per lambda
    fig_ca = None
    with_ca = [r for r in rows if not math.isnan(r["ca"])]
    if with_ca:
        fig_ca, axc = plt.subplots(1, 3, figsize=(13, 4))
        for lam in sorted({round(r["lam"], 9) for r in with_ca}):
            sel = sorted((r for r in with_ca if round(r["lam"], 9) == lam), key=lambda r: r["ca"])
            ca = [r["ca"] for r in sel]
            for a, key, label in ((axc[0], "LW", "L/W seen along y"), (axc[1], "theta", "inclination (deg)"),
                                  (axc[2], "f_over_rate", "f / shear rate")):
                a.plot(ca, [r[key] for r in sel], "o-", label=f"lambda = {lam:g}")
                a.set_xscale("log")
                a.set_xlabel("capillary number Ca")
                a.set_ylabel(label)
        axc[0].legend(fontsize=8)
        axc[1].set_title("S1: tank-treading measures over the last two periods (steady or not: the table)")
        fig_ca.tight_layout()
    with runs.Outputs(WHO) as out:  # every file renamed into place together
        out.figure(f"{prefix}.png", fig, dpi=120)
        if fig_ca is not None:
            out.figure(f"{prefix}_ca.png", fig_ca, dpi=120)
        out.text(f"{prefix}.csv", "\n".join(csv_lines) + "\n")
        out.text(f"{prefix}.md", "\n".join(md) + "\n")
    print("\n".join(md) + "\n")


if __name__ == "__main__":
    runs.cli(main)
