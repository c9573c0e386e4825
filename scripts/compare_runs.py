#!/usr/bin/python3
"""Compare two flowsolver runs of one scene made with different settings or versions.

    compare_runs.py RUN_A RUN_B [--time T_MS] [--markdown OUT.md]

For every cell at a common time (default: the last sample time both runs reached; values
linearly interpolated between samples): centroid x, DI, V/V_rest, A/A0, and B - A; over every
sample up to that time: the largest |V/V_rest - 1|, |A/A0 - 1| and wrong-side count; from
flow.h5: the time step, the largest density error and the lowest Gershgorin viscous bound;
from cell_events.csv: the leading cell's crossing of the narrowest point. It is how the
time-step and sound-speed changes of issue #12 were checked against the previous settings.

Bad input (a cells.csv, flow.h5 or cell_events.csv that is missing where needed, not of its
format, lacks a column or dataset, holds a value that is not finite or columns of unequal
length; a --time that is not a finite number within both runs' samples) exits 2 with one line
naming the file and the item; an unwritable --markdown exits 4.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import runs  # noqa: E402

WHO = "compare_runs"
COLS = ["time_ms", "x_um", "DI", "V_over_Vrest", "A_over_A0", "wrong_side"]


def series(d):
    path = os.path.join(d, "flow.h5")
    with runs.h5_file(path, WHO) as f:
        time = runs.h5_dataset(f, "timeseries/time", path, WHO)
        out = {"time": time}
        for k in ("dt", "max_density_error"):
            out[k] = runs.h5_dataset(f, f"timeseries/{k}", path, WHO, time.size)
        out["viscous_bound"] = (runs.h5_dataset(f, "timeseries/viscous_bound", path, WHO, time.size)
                                if "timeseries/viscous_bound" in f else None)
    if time.size == 0 or np.any(np.diff(time) <= 0):
        raise SystemExit(f"{WHO}: {path}: dataset timeseries/time: expected increasing sample times, "
                         f"got {time.size} value(s){' out of order' if time.size else ''}")
    return out


def crossing(d):
    """The leading cell's crossing of the narrowest point (ms; -1: not reached), None without a
    cell_events.csv."""
    path = os.path.join(d, "cell_events.csv")
    if not os.path.exists(path):
        return None
    _, _, rows, nums = runs.table(path, WHO, ["t_narrowest_ms"], "cell events")
    if not rows:
        raise SystemExit(f"{WHO}: {path}: no rows: expected one per cell")
    t = nums["t_narrowest_ms"][0]
    if not (t >= 0 or t == -1):
        raise SystemExit(f"{WHO}: {path} line {rows[0]['#line']}: column t_narrowest_ms: expected a time >= 0 or -1 "
                         f"(not reached), got '{rows[0]['t_narrowest_ms']}'")
    return t


def at(s, t, col):
    return float(np.interp(t, s["time_ms"], s[col]))


def main():
    ap = runs.ArgumentParser(WHO, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--time", type=runs.nonnegative, default=None, help="comparison time (ms)")
    ap.add_argument("--markdown", default=None)
    args = ap.parse_args()
    va, ca = runs.cells(args.a, WHO, COLS)
    vb, cb = runs.cells(args.b, WHO, COLS)
    if sorted(ca) != sorted(cb):
        raise SystemExit(f"{WHO}: {args.a}/cells.csv, {args.b}/cells.csv: the runs have different cells "
                         f"({sorted(ca)} / {sorted(cb)})")
    t_end = min(min(s["time_ms"][-1] for s in ca.values()), min(s["time_ms"][-1] for s in cb.values()))
    t = t_end if args.time is None else args.time
    t_start = max(max(s["time_ms"][0] for s in ca.values()), max(s["time_ms"][0] for s in cb.values()))
    if not t_start <= t <= t_end:
        raise SystemExit(f"{WHO}: argument --time: {t:g} ms, expected a time within both runs' samples of every cell "
                         f"({t_start:g} to {t_end:g} ms)")
    fa, fb = series(args.a), series(args.b)
    events = {args.a: crossing(args.a), args.b: crossing(args.b)}
    for f, d in ((fa, args.a), (fb, args.b)):
        if not (f["time"] <= t + 1e-12).any():
            raise SystemExit(f"{WHO}: {d}/flow.h5: dataset timeseries/time: no sample at or before --time {t:g} ms")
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
    lines.append("")
    for name, f, d in (("A", fa, args.a), ("B", fb, args.b)):
        m = f["time"] <= t + 1e-12
        vb_txt = "-" if f["viscous_bound"] is None else f"{np.min(f['viscous_bound'][m]):.4f}"
        tn = events[d]
        lines.append(f"{name}: dt {np.median(f['dt'][m]):.4e} us (median), largest density error "
                     f"{np.max(f['max_density_error'][m]):.4%}, lowest Gershgorin viscous bound {vb_txt}, "
                     "leading cell at the narrowest point at "
                     + ("- (no cell_events.csv)" if tn is None else f"{tn:.5f} ms (-1: not reached)"))
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.markdown:
        runs.write_atomic(args.markdown, text, WHO)


if __name__ == "__main__":
    runs.cli(main)
