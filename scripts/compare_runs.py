#!/usr/bin/python3
"""Compare two flowsolver runs of one scene made with different settings or versions.

    compare_runs.py RUN_A RUN_B [--time T_MS] [--markdown OUT.md]

For every cell at a common time (default: the last sample time both runs reached; values
linearly interpolated between samples): centroid x, DI, V/V_rest, A/A0, and B - A; over every
sample up to that time: the largest |V/V_rest - 1|, |A/A0 - 1| and wrong-side count; from
flow.h5: the time step, the largest density error and the lowest Gershgorin viscous bound;
from cell_events.csv: the leading cell's crossing of the narrowest point. It is how the
time-step and sound-speed changes of issue #12 were checked against the previous settings.
"""
import argparse
import csv
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

WHO = "compare_runs"
COLS = ["time_ms", "x_um", "DI", "V_over_Vrest", "A_over_A0", "wrong_side"]


def series(d):
    path = os.path.join(d, "flow.h5")
    try:
        with h5py.File(path, "r") as f:
            g = f["timeseries"]
            out = {k: np.asarray(g[k][()], dtype=float) for k in ("time", "dt", "max_density_error")}
            out["viscous_bound"] = np.asarray(g["viscous_bound"][()], dtype=float) if "viscous_bound" in g else None
            return out
    except (OSError, KeyError) as e:
        sys.exit(f"{WHO}: {path}: cannot read the time series ({e})")


def crossing(d):
    path = os.path.join(d, "cell_events.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
        return float(rows[0]["t_narrowest_ms"])
    except (OSError, KeyError, IndexError, ValueError):
        return -1.0


def at(s, t, col):
    return float(np.interp(t, s["time_ms"], s[col]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--time", type=float, default=None, help="comparison time (ms)")
    ap.add_argument("--markdown", default=None)
    args = ap.parse_args()
    va, ca = runs.cells(args.a, WHO, COLS)
    vb, cb = runs.cells(args.b, WHO, COLS)
    if sorted(ca) != sorted(cb):
        sys.exit(f"{WHO}: the runs have different cells ({sorted(ca)} / {sorted(cb)})")
    t_end = min(min(s["time_ms"][-1] for s in ca.values()), min(s["time_ms"][-1] for s in cb.values()))
    t = t_end if args.time is None else args.time
    if t > t_end:
        sys.exit(f"{WHO}: --time {t} ms is past the last common sample {t_end} ms")
    lines = [f"A: {args.a} ({va})", f"B: {args.b} ({vb})", f"compared at t = {t:.5f} ms", ""]
    lines += ["| cell | x A (um) | x B | DI A | DI B | dDI/DI | V/V_rest A | B | A/A0 A | B | max abs(V/V_rest-1) A / B | max abs(A/A0-1) A / B | wrong side max A / B |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in sorted(ca):
        sa, sb = {k: np.asarray(v) for k, v in ca[c].items()}, {k: np.asarray(v) for k, v in cb[c].items()}
        ma, mb = sa["time_ms"] <= t + 1e-12, sb["time_ms"] <= t + 1e-12
        da, db = at(sa, t, "DI"), at(sb, t, "DI")
        lines.append(
            f"| {c} | {at(sa, t, 'x_um'):.3f} | {at(sb, t, 'x_um'):.3f} | {da:.4f} | {db:.4f} | {(db - da) / da:+.2%} | "
            f"{at(sa, t, 'V_over_Vrest'):.4f} | {at(sb, t, 'V_over_Vrest'):.4f} | {at(sa, t, 'A_over_A0'):.4f} | "
            f"{at(sb, t, 'A_over_A0'):.4f} | {np.max(np.abs(sa['V_over_Vrest'][ma] - 1)):.4f} / "
            f"{np.max(np.abs(sb['V_over_Vrest'][mb] - 1)):.4f} | {np.max(np.abs(sa['A_over_A0'][ma] - 1)):.4f} / "
            f"{np.max(np.abs(sb['A_over_A0'][mb] - 1)):.4f} | {int(np.max(sa['wrong_side'][ma]))} / "
            f"{int(np.max(sb['wrong_side'][mb]))} |")
    fa, fb = series(args.a), series(args.b)
    lines.append("")
    for name, f, d in (("A", fa, args.a), ("B", fb, args.b)):
        m = f["time"] <= t + 1e-12
        vb_txt = "-" if f["viscous_bound"] is None else f"{np.min(f['viscous_bound'][m]):.4f}"
        lines.append(f"{name}: dt {np.median(f['dt'][m]):.4e} us (median), largest density error "
                     f"{np.max(f['max_density_error'][m]):.4%}, lowest Gershgorin viscous bound {vb_txt}, "
                     f"leading cell at the narrowest point at {crossing(d):.5f} ms (-1: not reached)")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.markdown:
        runs.write_atomic(args.markdown, text)


if __name__ == "__main__":
    main()
