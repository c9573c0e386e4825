#!/usr/bin/python3
"""S7 report: the force-extension curves of the stretch tool, one per K_S factor.

  s7.py --study DIR --factors "1 5 10 20" [--preset quick]

Reads DIR/ks_<f>/stretch.csv (the stretch tool's table; its first line names the version and
the membrane file) and writes DIR/s7.csv (every row, with its factor), DIR/s7.md (per factor:
the shear modulus mu = sqrt(3) K_S / 4, the small-force slope, the distance to the measured
curve; the nearest factor), DIR/s7_diameters.png (axial and transverse diameter against force,
one curve per factor, the measured means for reference).

Reference: Mills, Qie, Dao, Lim, Suresh (2004), "Nonlinear elastic and viscoelastic deformation
of the human red blood cell with optical tweezers", Mech. Chem. Biosyst. 1(3):169-180: the mean
axial and transverse diameters of healthy cells against the stretching force (their figure of
the force-extension data), as digitised for HemoCell's stretchCell validation
(UvaCsl/HemoCell, examples/stretchCell/validation/reference-bounds.dat), rounded to 0.1 um.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

# force (pN), mean axial (um), mean transverse (um): Mills et al. 2004 (see above)
MILLS_2004 = [
    (0, 7.9, 7.9), (16, 9.3, 6.2), (19, 9.6, 6.3), (31, 10.5, 5.7), (38, 11.1, 5.4), (47, 11.9, 5.1),
    (67, 12.9, 4.6), (88, 13.8, 4.6), (109, 14.3, 4.6), (130, 15.2, 4.5), (151, 15.6, 4.3),
    (173, 16.1, 4.6), (193, 16.3, 4.4),
]
# shear modulus of healthy cells measured with optical tweezers, uN/m (the same paper's fit
# with a hyperelastic membrane: mu0 = 5.3, range 4-10 in Dao et al. 2003, J. Mech. Phys. Solids 51:2259)
MU_MEASURED = (5.3, 4.0, 10.0)


def read_case(path):
    with open(path) as f:
        header = f.readline().strip()
        if not header.startswith("# stretch"):
            sys.exit(f"s7.py: {path}: not a stretch table (first line: {header[:60]!r})")
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"s7.py: {path}: no rows")
    meta = {}
    for part in header.split(";"):
        part = part.strip()
        if part.startswith("lattice shear modulus mu ="):
            meta["mu"] = float(part.split("=")[1].split()[0])
        elif part.startswith("rbcflow"):
            meta["version"] = part
    return meta, rows


def rest_shape_kind(study, f):
    """'biconcave' or 'not biconcave' as shapegen judged the case's rest shape (its log)."""
    log = os.path.join(study, f"ks_{f}", "shapegen.log")
    try:
        text = open(log).read()
    except OSError:
        return "?"
    return "not biconcave" if "NOT biconcave" in text else ("biconcave" if "biconcave discocyte" in text else "?")


def residual_ok(r, tol_pN=1e-2):
    return float(r["max_residual_pN"]) <= tol_pN


def distance_to_measured(rows):
    """RMS difference (um) of the axial and transverse diameters at the measured forces within
    the model's force range (linear interpolation of the model's converged rows)."""
    good = [r for r in rows if residual_ok(r)]
    F = np.array([float(r["force_pN"]) for r in good])
    A = np.array([float(r["axial_um"]) for r in good])
    T = np.array([float(r["transverse_um"]) for r in good])
    d = []
    for f, a, t in MILLS_2004:
        if F.size >= 2 and F.min() <= f <= F.max():
            d += [np.interp(f, F, A) - a, np.interp(f, F, T) - t]
    return math.sqrt(np.mean(np.square(d))) if d else float("nan"), len(d) // 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--study", required=True)
    ap.add_argument("--factors", required=True)
    ap.add_argument("--preset", default="")
    a = ap.parse_args()
    factors = a.factors.split()
    cases = {}
    for f in factors:
        cases[f] = read_case(os.path.join(a.study, f"ks_{f}", "stretch.csv"))

    with open(os.path.join(a.study, "s7.csv.tmp"), "w", newline="") as out:
        w = None
        for f, (meta, rows) in cases.items():
            for r in rows:
                if w is None:
                    w = csv.DictWriter(out, ["ks_factor"] + list(r.keys()))
                    w.writeheader()
                w.writerow({"ks_factor": f, **r})
    os.replace(os.path.join(a.study, "s7.csv.tmp"), os.path.join(a.study, "s7.csv"))

    versions = sorted({m.get("version", "?") for m, _ in cases.values()})
    lines = [f"# S7 stretching{' (' + a.preset + ' preset)' if a.preset else ''}: force-extension per K_S factor", "",
             f"Made by {', '.join(versions)}" + (" (MIXED VERSIONS)" if len(versions) > 1 else "") + ".",
             "Measured reference: Mills et al. 2004 (mean diameters of healthy cells; see pipelines/s7/s7.py), "
             f"shear modulus {MU_MEASURED[0]} uN/m (range {MU_MEASURED[1]}-{MU_MEASURED[2]}).", "",
             "| K_S factor | mu (uN/m) | rest shape (shapegen) | D0 (um) | d(axial)/dF first step (um/pN) | axial / transverse at max force (um) "
             "| A/A0, V/V0 at max force | unconverged rows | RMS distance to Mills 2004 (um, points) |",
             "|---|---|---|---|---|---|---|---|---|"]
    best = None
    for f, (meta, rows) in cases.items():
        r0, r1, rl = rows[0], rows[1], rows[-1]
        slope = (float(r1["axial_um"]) - float(r0["axial_um"])) / max(float(r1["force_pN"]) - float(r0["force_pN"]), 1e-30)
        dist, n = distance_to_measured(rows)
        bad = sum(not residual_ok(r) for r in rows)
        lines.append(f"| {f} | {meta.get('mu', float('nan')) * 1e6:.3g} | {rest_shape_kind(a.study, f)} | {float(r0['axial_um']):.2f} | {slope:.3g} | "
                     f"{float(rl['axial_um']):.2f} / {float(rl['transverse_um']):.2f} at {float(rl['force_pN']):.0f} pN | "
                     f"{float(rl['A_over_A0']):.4f}, {float(rl['V_over_V0']):.3f} | {bad} | {dist:.2f} ({n}) |")
        if not math.isnan(dist) and (best is None or dist < best[1]):
            best = (f, dist)
    lines += ["", f"Nearest to the measured curve: K_S factor {best[0]} (RMS {best[1]:.2f} um)." if best else
              "No factor overlaps the measured force range.", "",
              "Rows whose residual force exceeds 0.01 pN (the minimiser did not reach equilibrium) are left out of "
              "the distance and drawn hollow."]
    with open(os.path.join(a.study, "s7.md.tmp"), "w") as out:
        out.write("\n".join(lines) + "\n")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (f, (meta, rows)) in enumerate(cases.items()):
        c = colors[i % len(colors)]
        F = [float(r["force_pN"]) for r in rows]
        ok = [residual_ok(r) for r in rows]
        for key, ls, lab in (("axial_um", "-", "axial"), ("transverse_um", "--", "transverse")):
            y = [float(r[key]) for r in rows]
            ax.plot(F, y, ls, color=c, label=f"K_S x {f}, {lab}")
            ax.scatter([x for x, k in zip(F, ok) if k], [v for v, k in zip(y, ok) if k], color=c, s=12)
            ax.scatter([x for x, k in zip(F, ok) if not k], [v for v, k in zip(y, ok) if not k], facecolors="none",
                       edgecolors=c, s=30)
    mf = [m[0] for m in MILLS_2004]
    ax.plot(mf, [m[1] for m in MILLS_2004], "ks", ms=4, label="Mills et al. 2004, axial")
    ax.plot(mf, [m[2] for m in MILLS_2004], "k^", ms=4, label="Mills et al. 2004, transverse")
    ax.set_xlabel("stretching force F (pN)")
    ax.set_ylabel("diameter (um)")
    ax.set_title(f"S7 force-extension{' (' + a.preset + ')' if a.preset else ''}", fontsize=10)
    fig.text(0.01, 0.01, ", ".join(versions), fontsize=7)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png = os.path.join(a.study, "s7_diameters.png")
    fig.savefig(png + ".tmp.png", dpi=110)
    os.replace(png + ".tmp.png", png)
    os.replace(os.path.join(a.study, "s7.md.tmp"), os.path.join(a.study, "s7.md"))
    print("\n".join(lines))
    print(f"wrote {a.study}/s7.csv, s7.md, s7_diameters.png")


if __name__ == "__main__":
    main()
