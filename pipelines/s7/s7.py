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

Bad input (a factor that is not a positive number or is given twice, a directory of another
spelling beside ks_<f>, a stretch.csv that is missing, is not the stretch tool's table, lacks a
column, has a row with too few fields or a value that is not finite, fewer than two rows or
forces that do not increase) exits 2 with one line naming the file and the item, and writes
nothing.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py, canon.py
import runs  # noqa: E402

WHO = "s7.py"
NUMERIC = ["force_pN", "axial_um", "transverse_um", "A_over_A0", "V_over_V0", "max_residual_pN"]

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
    """(meta, header, rows) of a stretch table; every number of NUMERIC finite, at least two rows,
    the forces increasing; meta: the shear modulus mu (N/m; NaN where the first line has none) and
    the version."""
    comments, header, rows, _ = runs.table(path, WHO, NUMERIC, "stretch table")
    first = comments[0] if comments else ""
    if not first.startswith("# stretch"):
        raise SystemExit(f"{WHO}: {path} line 1: expected the stretch tool's first line '# stretch ...', got "
                         f"{first[:60]!r}")
    if len(rows) < 2:
        raise SystemExit(f"{WHO}: {path}: {len(rows)} row(s), expected at least two (the first step's slope)")
    for prev, r in zip(rows, rows[1:]):
        if not float(r["force_pN"]) > float(prev["force_pN"]):
            raise SystemExit(f"{WHO}: {path} line {r['#line']}: column force_pN: {r['force_pN']} after "
                             f"{prev['force_pN']}: expected increasing forces")
    meta = {"mu": math.nan}
    for part in first.split(";"):
        part = part.strip()
        if part.startswith("lattice shear modulus mu ="):
            try:
                mu = float(part.split("=")[1].split()[0])
            except (ValueError, IndexError):
                mu = math.nan
            if not (math.isfinite(mu) and mu > 0):
                raise SystemExit(f"{WHO}: {path} line 1: lattice shear modulus mu: expected a positive number (N/m), "
                                 f"got '{part}'")
            meta["mu"] = mu
        elif part.startswith("rbcflow"):
            meta["version"] = part
    return meta, header, rows


def rest_shape_kind(study, f):
    """'biconcave' or 'not biconcave' as shapegen judged the case's rest shape (its log)."""
    log = os.path.join(study, f"ks_{f}", "shapegen.log")  # f canonical (runs.fmt)
    try:
        with open(log, errors="replace") as f:  # a log, read for two phrases: any bytes will do
            text = f.read()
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


def main(argv=None):
    ap = runs.ArgumentParser(WHO, description=__doc__.split("\n")[0])
    ap.add_argument("--study", required=True)
    ap.add_argument("--factors", required=True)
    ap.add_argument("--preset", default="")
    a = ap.parse_args(argv)
    runs.study_dir(a.study, WHO)
    factors = [runs.fmt(f) for f in runs.number_list(a.factors, "--factors (S7_KS_FACTORS)", WHO)]
    cases = {}
    for f in factors:
        d = runs.case_dir(a.study, "ks_", f, WHO, "K_S factor")
        cases[f] = read_case(os.path.join(d, "stretch.csv"))

    table = [["ks_factor"] + next(iter(cases.values()))[1]]
    for f, (meta, header, rows) in cases.items():
        if ["ks_factor"] + header != table[0]:
            raise SystemExit(f"{WHO}: {os.path.join(a.study, 'ks_' + f, 'stretch.csv')}: columns {','.join(header)}, "
                             f"expected those of ks_{factors[0]}/stretch.csv ({','.join(table[0][1:])})")
        table += [[f] + [r[c] for c in header] for r in rows]
    cases = {f: (meta, rows) for f, (meta, _, rows) in cases.items()}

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
    with runs.Outputs(WHO) as out:  # every file renamed into place together
        out.figure(os.path.join(a.study, "s7_diameters.png"), fig)
        out.text(os.path.join(a.study, "s7.csv"), runs.csv_text(table))
        out.text(os.path.join(a.study, "s7.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {a.study}/s7.csv, s7.md, s7_diameters.png")


if __name__ == "__main__":
    runs.cli(main)
