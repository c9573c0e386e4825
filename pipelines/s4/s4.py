#!/usr/bin/python3
"""S4 report: the bending stiffness (five RBCs, one run per factor on K_B).

  s4.py --study DIR --factors "0.1 1 10" [--past 10] [--rest-time 0.05] [--frame-times "0.1 0.3"] [--preset quick]

Reads DIR/kb_<f>/ (the flow run of factor f: cells.csv, scene.toml, done) and DIR/rest_kb_<f>/
(the same cells with no flow for --rest-time ms), and DIR/frames/ (render_cells.py's frames, if
any), and writes into DIR
  s4.csv           every sample of every flow run: factor, cell, time, centre x, DI, E_total, E_b/K_b,
                   E_B, E_B/E_B(0)
  s4_summary.csv   per factor: run state, end time, the average over the RBCs of their largest total
                   energy, of their largest E_b/K_b and of their largest E_B/E_B(0), each over the
                   common window [0, T_c] (T_c: the shortest flow run's last sample, so that factors are
                   compared at the same times) and over the whole run, and the rest check (DI and
                   E_b/K_b at 0 and at the end)
  s4.md            the same as a table, plus what the rest check says
  s4_energy.png    each RBC's total membrane energy against time, one panel per factor
  s4_vs_kb.png     the averages of the largest total energy, E_b/K_b and E_B/E_B(0) against the factor
  s4_shapes.png    the rendered frames as one panel (rows: factors, columns: times), when DIR/frames exists

E_b/K_b is MODEL.md's measure (the published form's sum over edges of tan^2 of each edge's angle
change from the rest shape); E_B/E_B(0) is the bending energy the membrane forces come from (the
run's bending form, E_bending_J) over its value at t = 0, the rest shape's. The two can disagree:
edge-angle changes that cancel in a node's sum cost the discrete Helfrich form nothing.

Bad input (a factor that is not a positive number or is given twice, a run directory of another
spelling beside kb_<f>, a cells.csv / scene.toml / done / wall_seconds that does not hold what
is expected, a number option that is not finite) exits 2 with one line naming the file and the
item, and writes nothing.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py, canon.py
import runs  # noqa: E402

WHO = "s4.py"
COLUMNS = ["time_ms", "x_um", "DI", "E_total_J", "Eb_over_Kb_um", "E_bending_J"]


def add_bending_ratio(cells, where):
    """Each cell's E_bending_J over its value at the first sample, as the column Eb_ratio."""
    for cell, s in cells.items():
        e0 = s["E_bending_J"][0]
        if not e0 > 0:
            raise SystemExit(f"{WHO}: {where}: cell {cell}: bending energy at the first sample is {e0!r}, "
                             "expected > 0 (the rest shape's)")
        s["Eb_ratio"] = [e / e0 for e in s["E_bending_J"]]


def largest(series, key, t_max=math.inf):
    """Per cell, the largest value of `key` at t <= t_max; their mean and the per-cell values."""
    per = []
    for s in series.values():
        v = [y for t, y in zip(s["time_ms"], s[key]) if t <= t_max + 1e-12]
        if v:
            per.append(max(v))
    return (sum(per) / len(per) if per else math.nan), per


def read_flow(study, f, past):
    d = runs.case_dir(study, "kb_", f, WHO, "K_B factor")
    case = {"factor": float(f), "dir": d, "state": runs.state(d, WHO), "cells": {}, "version": "",
            "wall": runs.wall_seconds(d, WHO)}
    if case["state"] in ("missing", "unfinished"):
        return case
    sc = runs.scene(d, WHO)
    throat = runs.scene_value(sc, "capillary.constriction_x", d, WHO)
    case["version"], case["cells"] = runs.cells(d, WHO, COLUMNS)
    add_bending_ratio(case["cells"], os.path.join(d, "cells.csv"))
    lead = case["cells"][min(case["cells"])]
    if case["state"] == "finished":
        case["state"] = "done" if lead["x_um"][-1] - throat >= past - 0.5 else "stopped at the time cap"
    return case


def read_rest(study, f):
    d = runs.case_dir(study, "rest_kb_", f, WHO, "K_B factor")
    rest = {"state": runs.state(d, WHO)}
    if rest["state"] != "finished":
        return rest
    rest["version"], cells = runs.cells(d, WHO, COLUMNS)
    n = len(cells)
    mean = lambda key, k: sum(s[key][k] for s in cells.values()) / n
    rest.update(DI0=mean("DI", 0), DI1=mean("DI", -1), Eb0=mean("Eb_over_Kb_um", 0), Eb1=mean("Eb_over_Kb_um", -1),
                t1=min(s["time_ms"][-1] for s in cells.values()))
    return rest


def main(argv=None):
    ap = runs.ArgumentParser(WHO, description=__doc__.split("\n")[0])
    ap.add_argument("--study", required=True)
    ap.add_argument("--factors", required=True)
    ap.add_argument("--past", type=runs.nonnegative, default=10.0)
    ap.add_argument("--rest-time", type=runs.positive, default=0.05)
    ap.add_argument("--frame-times", default="")
    ap.add_argument("--preset", default="")
    a = ap.parse_args(argv)
    runs.study_dir(a.study, WHO)
    factors = [runs.fmt(f) for f in runs.number_list(a.factors, "--factors (S4_FACTORS)", WHO)]
    times = runs.times_list(a.frame_times, "--frame-times (S4_FRAME_TIMES)", WHO)
    cases = [read_flow(a.study, f, a.past) for f in factors]
    rests = [read_rest(a.study, f) for f in factors]
    ran = [c for c in cases if c["cells"]]
    if not ran:  # a typo'd study, or make not run: a report of nothing but "missing"
        raise SystemExit(f"{WHO}: {a.study}: no flow run of the factors {', '.join(factors)} has samples "
                         f"({', '.join(sorted({c['state'] for c in cases}))}): expected kb_<f>/done and cells.csv")
    t_c = min((min(s["time_ms"][-1] for s in c["cells"].values()) for c in ran), default=math.nan)

    summary = [["kb_factor", "state", "t_end_ms", "wall_s", "mean_max_E_total_J_common", "mean_max_Eb_over_Kb_um_common",
                "mean_max_E_total_J_run", "mean_max_Eb_over_Kb_um_run", "t_common_ms", "rest_state", "rest_DI_start",
                "rest_DI_end", "rest_Eb_over_Kb_start_um", "rest_Eb_over_Kb_end_um", "mean_max_EB_ratio_common",
                "mean_max_EB_ratio_run"]]
    for c, r in zip(cases, rests):
        row = [runs.fmt(c["factor"]), c["state"]]
        if c["cells"]:
            c["E_common"], _ = largest(c["cells"], "E_total_J", t_c)
            c["Eb_common"], _ = largest(c["cells"], "Eb_over_Kb_um", t_c)
            c["E_run"], _ = largest(c["cells"], "E_total_J")
            c["Eb_run"], _ = largest(c["cells"], "Eb_over_Kb_um")
            c["R_common"], _ = largest(c["cells"], "Eb_ratio", t_c)
            c["R_run"], _ = largest(c["cells"], "Eb_ratio")
            c["t_end"] = c["cells"][min(c["cells"])]["time_ms"][-1]
            row += [c["t_end"], c["wall"], c["E_common"], c["Eb_common"], c["E_run"], c["Eb_run"], t_c]
        else:
            row += [""] * 7
        row += [r["state"]] + ([r["DI0"], r["DI1"], r["Eb0"], r["Eb1"]] if "DI0" in r else [""] * 4)
        row += [c["R_common"], c["R_run"]] if c["cells"] else [""] * 2
        summary.append(row)

    versions = sorted({c["version"] for c in ran if c["version"]} | {r["version"] for r in rests if r.get("version")})
    window = (f"'common' over t <= T_c = {t_c:.4f} ms (the shortest run), so that factors are compared at the same times"
              if ran else "no flow run has samples yet")
    title = f"S4 bending stiffness{' (' + a.preset + ' preset)' if a.preset else ''}"
    lines = [f"# {title}", "",
             f"Five RBCs, d_c = 5.2 um, 500 Pa; every cell from the default rest shape with K_B times the factor. "
             f"Each run until the 1st RBC's centre is {a.past:g} um past the narrowest point or the time cap. "
             f"Largest energies are per RBC, averaged over the RBCs; {window}. Made by {', '.join(versions) or '?'}"
             + (" (MIXED VERSIONS)" if len(versions) > 1 else "") + ".", "",
             "| K_B factor | run | t end (ms) | wall (s) | mean max E_total, t <= T_c (J) | mean max E_b/K_b, t <= T_c (um) "
             "| mean max E_total, run (J) | mean max E_b/K_b, run (um) | mean max E_B/E_B(0), t <= T_c "
             "| mean max E_B/E_B(0), run |", "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        if c["cells"]:
            lines.append(f"| {runs.fmt(c['factor'])} | {c['state']} | {c['t_end']:.4f} | {c['wall']:.0f} | "
                         f"{c['E_common']:.4e} | {c['Eb_common']:.4f} | {c['E_run']:.4e} | {c['Eb_run']:.4f} | "
                         f"{c['R_common']:.4f} | {c['R_run']:.4f} |")
        else:
            lines.append(f"| {runs.fmt(c['factor'])} | {c['state']} | - | - | - | - | - | - | - | - |")
    lines += ["", "E_b/K_b: MODEL.md's sum over edges of tan^2 of half each edge's angle change from the rest "
              "shape; E_B/E_B(0): the bending energy of the run's own bending form over the rest shape's, the "
              "energy the bending forces come from. Edge-angle changes that cancel in a node's sum raise the "
              "first and cost the discrete Helfrich form nothing.", "",
              f"Rest check: the same five cells with no flow for {a.rest_time:g} ms (cell averages). A factor far "
              "from 1 starts the cells out of equilibrium: DI and E_b/K_b move away from the rest shape's.", "",
              "| K_B factor | rest run | DI at 0 | DI at end | change | E_b/K_b at 0 (um) | E_b/K_b at end (um) |",
              "|---|---|---|---|---|---|---|"]
    for f, r in zip(factors, rests):
        if "DI0" in r:
            lines.append(f"| {runs.fmt(f)} | {r['state']} ({r['t1']:.4f} ms) | {r['DI0']:.4f} | {r['DI1']:.4f} | "
                         f"{r['DI1'] - r['DI0']:+.4f} | {r['Eb0']:.4f} | {r['Eb1']:.4f} |")
        else:
            lines.append(f"| {runs.fmt(f)} | {r['state']} | - | - | - | - | - |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = max(1, len(cases))
    cols = min(4, n)
    rows_ = math.ceil(n / cols)
    fig, axs = plt.subplots(rows_, cols, figsize=(3.6 * cols, 2.8 * rows_), squeeze=False, sharex=True)
    for ax, c in zip(axs.flat, cases):
        for cell, s in sorted(c["cells"].items()):
            ax.plot(s["time_ms"], s["E_total_J"], label=f"RBC {cell}")
        ax.set_title(f"K_B x {runs.fmt(c['factor'])}" + ("" if c["cells"] else f" ({c['state']})"), fontsize=9)
        ax.set_xlabel("time (ms)", fontsize=8)
        ax.set_ylabel("total membrane energy (J)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        if c["cells"]:
            ax.legend(fontsize=6)
    for ax in list(axs.flat)[len(cases):]:
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    fig.text(0.01, 0.005, ", ".join(versions), fontsize=6)
    fig.tight_layout()
    out = runs.Outputs(WHO)
    out.figure(os.path.join(a.study, "s4_energy.png"), fig)

    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(14, 3.8))
    have = [c for c in cases if c["cells"]]
    for key, run_key, ax, lab in (("E_common", "E_run", ax1, "mean of the RBCs' largest total energy (J)"),
                                  ("Eb_common", "Eb_run", ax2, "mean of the RBCs' largest E_b/K_b (um)"),
                                  ("R_common", "R_run", ax3, "mean of the RBCs' largest E_B / E_B(0)")):
        ax.plot([c["factor"] for c in have], [c[key] for c in have], "o-", label=f"t <= T_c = {t_c:.3f} ms")
        ax.plot([c["factor"] for c in have], [c[run_key] for c in have], "s--", label="whole run")
        ax.set_xscale("log")
        ax.set_xlabel("K_B factor")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.text(0.01, 0.01, ", ".join(versions), fontsize=7)
    fig.tight_layout()
    out.figure(os.path.join(a.study, "s4_vs_kb.png"), fig)

    frames_dir = os.path.join(a.study, "frames")
    outputs = ["s4.csv", "s4_summary.csv", "s4.md", "s4_energy.png", "s4_vs_kb.png"]
    if os.path.exists(os.path.join(frames_dir, "frames.csv")) and times:
        import matplotlib.image as mpimg
        fig, axs = plt.subplots(len(factors), len(times), figsize=(4.2 * len(times), 1.5 * len(factors) + 0.5),
                                squeeze=False)
        for i, f in enumerate(factors):
            for k in range(len(times)):
                ax = axs[i, k]
                ax.axis("off")
                png = os.path.join(frames_dir, f"kb_{runs.fmt(f)}_{k}.png")
                if os.path.exists(png):
                    try:
                        ax.imshow(mpimg.imread(png))
                    except (OSError, ValueError, SyntaxError) as e:  # PIL's errors on a file that is not a PNG
                        raise SystemExit(f"{WHO}: {png}: not a readable PNG frame ({e})")
                else:
                    ax.text(0.5, 0.5, f"K_B x {runs.fmt(f)}: run ended before {times[k]:g} ms", ha="center",
                            fontsize=7, transform=ax.transAxes)
        fig.suptitle(f"{title}: shapes at t = {', '.join(f'{t:g}' for t in times)} ms (rows: K_B factors "
                     f"{', '.join(factors)}); colour: membrane energy density", fontsize=9)
        fig.text(0.01, 0.005, ", ".join(versions), fontsize=6)
        fig.tight_layout()
        out.figure(os.path.join(a.study, "s4_shapes.png"), fig, dpi=100)
        outputs.append("s4_shapes.png")
        lines += ["", f"Shapes: s4_shapes.png (rendered by render_cells.py at t = {a.frame_times} ms)."]
    else:
        lines += ["", "Shapes: no rendered frames (pvbatch missing); the VTK shapes are in each kb_<f>/cells.pvd."]

    rows = [["kb_factor", "cell", "time_ms", "x_um", "DI", "E_total_J", "Eb_over_Kb_um", "E_bending_J", "EB_over_EB0"]]
    for c in cases:
        for cell, s in sorted(c["cells"].items()):
            for t, x, di, e, eb, b, r in zip(s["time_ms"], s["x_um"], s["DI"], s["E_total_J"], s["Eb_over_Kb_um"],
                                             s["E_bending_J"], s["Eb_ratio"]):
                rows.append([runs.fmt(c["factor"]), cell, t, x, di, e, eb, b, r])
    with out:  # every file renamed into place together; none where anything above failed
        out.text(os.path.join(a.study, "s4.csv"), runs.csv_text(rows))
        out.text(os.path.join(a.study, "s4_summary.csv"), runs.csv_text(summary))
        out.text(os.path.join(a.study, "s4.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {', '.join(outputs)} in {a.study}")


if __name__ == "__main__":
    runs.cli(main)
