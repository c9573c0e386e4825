#!/usr/bin/python3
"""S3 report: the effect of the initial position (one RBC, several l1).

  s3.py --study DIR --l1s "3.4 11.4 19.4" [--past 10] [--preset quick]

Reads DIR/l1_<l1>/cells.csv (flowsolver's per-cell samples; cell 1), DIR/l1_<l1>/scene.toml
(the narrowest point capillary.constriction_x) and DIR/l1_<l1>/done, and writes DIR/s3.csv
(every sample: l1, time, centre x, x - x_throat, DI), DIR/s3.md (per case: the largest DI, when
and where it occurs, how far the run got) and DIR/s3_di.png (DI against time, and against the
centre's distance to the narrowest point x - x_throat, one curve per l1).
A case whose run is missing or unfinished is listed as such and left out of the plots (when no
case has a run, there is no report: exit 2).
Bad input (a list value that is not a positive number or is given twice, a run directory of
another spelling beside l1_<l1>, a cells.csv / scene.toml / done that does not hold what is
expected) exits 2 with one line naming the file and the item, and writes nothing.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py, canon.py
import runs  # noqa: E402
from runs import fmt  # noqa: E402

WHO = "s3.py"


def read_case(study, l1, past):
    d = runs.case_dir(study, "l1_", l1, WHO, "l1")
    case = {"l1": float(l1), "dir": d, "state": runs.state(d, WHO), "t": [], "x": [], "DI": [], "version": "",
            "throat": math.nan}
    if case["state"] in ("missing", "unfinished"):
        return case
    case["throat"] = runs.scene_value(runs.scene(d, WHO), "capillary.constriction_x", d, WHO)
    case["version"], cells = runs.cells(d, WHO, ["time_ms", "x_um", "DI"])
    if 1 not in cells:
        raise SystemExit(f"{WHO}: {d}/cells.csv: no samples of cell 1")
    case["t"], case["x"], case["DI"] = cells[1]["time_ms"], cells[1]["x_um"], cells[1]["DI"]
    if case["state"] == "finished":
        reached = case["x"][-1] - case["throat"] >= past - 0.5  # the stop rule (within a sample's travel)
        case["state"] = "done" if reached else "stopped at the time cap"
    return case


def summary(case):
    """Largest DI, its time and x - x_throat (nan where there are no samples)."""
    if not case["DI"]:
        return math.nan, math.nan, math.nan
    k = max(range(len(case["DI"])), key=lambda i: case["DI"][i])
    return case["DI"][k], case["t"][k], case["x"][k] - case["throat"]


def main(argv=None):
    ap = runs.ArgumentParser(WHO, description=__doc__.split("\n")[0])
    ap.add_argument("--study", required=True)
    ap.add_argument("--l1s", required=True)
    ap.add_argument("--past", type=runs.nonnegative, default=10.0)
    ap.add_argument("--preset", default="")
    a = ap.parse_args(argv)
    runs.study_dir(a.study, WHO)
    cases = [read_case(a.study, l1, a.past) for l1 in runs.number_list(a.l1s, "--l1s (S3_L1S)", WHO)]
    if not any(c["t"] for c in cases):  # a typo'd study, or make not run: a report of nothing but "missing"
        raise SystemExit(f"{WHO}: {a.study}: no run of l1 {', '.join(fmt(c['l1']) for c in cases)} has samples "
                         f"({', '.join(sorted({c['state'] for c in cases}))}): expected l1_<l1>/done and cells.csv")

    rows = [["l1_um", "time_ms", "x_um", "x_minus_throat_um", "DI"]]
    for c in cases:
        for t, x, di in zip(c["t"], c["x"], c["DI"]):
            rows.append([fmt(c["l1"]), t, x, x - c["throat"], di])
    versions = sorted({c["version"] for c in cases if c["version"]})
    title = f"S3 initial position{' (' + a.preset + ' preset)' if a.preset else ''}"
    lines = [f"# {title}", "",
             f"One RBC in the S2 capillary; each run until its centre is {a.past:g} um past the narrowest point. "
             f"Made by {', '.join(versions) or '?'}" + (" (MIXED VERSIONS)" if len(versions) > 1 else "") + ".", "",
             "| l1 (um) | run | max DI | at t (ms) | at x - x_throat (um) | last sample: t (ms), x - x_throat (um) |",
             "|---|---|---|---|---|---|"]
    for c in cases:
        di, t, dx = summary(c)
        last = f"{c['t'][-1]:.4f}, {c['x'][-1] - c['throat']:.2f}" if c["t"] else "-"
        lines.append(f"| {fmt(c['l1'])} | {c['state']} | {di:.4f} | {t:.4f} | {dx:.2f} | {last} |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for c in cases:
        if not c["t"]:
            continue
        lab = f"l1 = {fmt(c['l1'])} um" + ("" if c["state"] == "done" else f" ({c['state']})")
        ax1.plot(c["t"], c["DI"], label=lab)
        ax2.plot([x - c["throat"] for x in c["x"]], c["DI"], label=lab)
    ax1.set_xlabel("time (ms)")
    ax2.set_xlabel("centre's distance to the narrowest point, x - x_throat (um)")
    for ax in (ax1, ax2):
        ax.set_ylabel("deformation index DI")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax2.axvline(0, color="k", lw=0.6)
    fig.suptitle(title, fontsize=10)
    fig.text(0.01, 0.01, ", ".join(versions), fontsize=7)
    fig.tight_layout()
    with runs.Outputs(WHO) as out:
        out.figure(os.path.join(a.study, "s3_di.png"), fig)
        out.text(os.path.join(a.study, "s3.csv"), runs.csv_text(rows))
        out.text(os.path.join(a.study, "s3.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {a.study}/s3.csv, s3.md, s3_di.png")


if __name__ == "__main__":
    runs.cli(main)
