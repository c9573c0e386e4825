#!/usr/bin/python3
"""S5 report: RBCs through a narrow capillary (a straight narrow section).

  s5.py --run DIR [--out DIR] [--past 5] [--frames 6] [--preset quick]

Reads the run directory DIR (flowsolver's cells.csv, cells.pvd + cells_*.vtp, wall.vtp and the
resolved scene.toml; `done` from flow_run.sh) and writes into --out (default: DIR's parent)
  s5.csv         every sample: cell, time, centre x, x - narrow start, DI, mean velocity, rear depth
  s5.md          per cell: largest DI and when, mean velocity in the narrow section, the rear
                 depth on entry and at the end, the times its sign changes; per frame of the
                 strip, each cell's position and rear depth
  s5_series.png  DI, mean velocity and rear depth against time, one curve per RBC
  s5_frames.png  a strip of side views (the membranes and the wall cut by the plane through
                 the cells' axis) at evenly spaced output times, each cell labelled with its rear
                 depth: > 0 rear face concave at the axis (parachute), < 0 convex (bullet)
The rear depth (cells.csv rear_depth_um; README "S5"): the rear point of the cell on its axis
minus the rearmost point of its rim (the nodes at >= 0.8 of the largest distance from the axis),
along the flow.
Bad input (no run at DIR, a cells.csv / scene.toml / done / wall_seconds / cells.pvd / .vtp that
does not hold what is expected, a number option that is not finite) exits 2 with one line naming
the file and the item, and writes nothing.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))  # runs.py, canon.py
import runs  # noqa: E402

WHO = "s5.py"
COLUMNS = ["time_ms", "x_um", "vx_m_per_s", "DI", "rear_depth_um"]


def sign_changes(t, y):
    """Times (interpolated) where y changes sign."""
    out = []
    for k in range(1, len(y)):
        if (y[k - 1] < 0) != (y[k] < 0) and y[k] != y[k - 1]:
            out.append(t[k - 1] + (0 - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]))
    return out


def shape_word(depth):
    return "parachute (rear concave)" if depth > 0 else "bullet (rear convex)"


def main(argv=None):
    ap = runs.ArgumentParser(WHO, description=__doc__.split("\n")[0])
    ap.add_argument("--run", required=True)
    ap.add_argument("--out", default=None)
    ap.add_argument("--past", type=runs.nonnegative, default=5.0,
                    help="um past the narrow section's end (the stop rule)")
    ap.add_argument("--frames", type=runs.positive_int, default=6)
    ap.add_argument("--preset", default="")
    a = ap.parse_args(argv)
    d = a.run
    out = a.out or os.path.dirname(os.path.abspath(d))
    if not os.path.isdir(d):
        raise SystemExit(f"{WHO}: {d}: no such run directory")
    st = runs.state(d, WHO)
    if st == "missing":
        raise SystemExit(f"{WHO}: {d}: no run there (no done, no checkpoint)")
    sc = runs.scene(d, WHO)
    x_mid = runs.scene_value(sc, "capillary.constriction_x", d, WHO)
    l_narrow = runs.scene_value(sc, "capillary.narrow_length", d, WHO)
    d_c = runs.scene_value(sc, "capillary.constriction_diameter", d, WHO)
    x0, x1 = x_mid - 0.5 * l_narrow, x_mid + 0.5 * l_narrow
    version, cells = runs.cells(d, WHO, COLUMNS)
    lead = cells[min(cells)]
    if st == "finished":
        st = "done" if lead["x_um"][-1] >= x1 + a.past - 0.5 else "stopped at the time cap"

    rows = [["cell", "time_ms", "x_um", "x_minus_narrow_start_um", "DI", "v_mm_per_s", "rear_depth_um"]]
    for c, s in sorted(cells.items()):
        for t, x, v, di, rd in zip(s["time_ms"], s["x_um"], s["vx_m_per_s"], s["DI"], s["rear_depth_um"]):
            rows.append([c, t, x, x - x0, di, v * 1e3, rd])
    title = f"S5 narrow capillary{' (' + a.preset + ' preset)' if a.preset else ''}"
    lines = [f"# {title}", "",
             f"{len(cells)} RBCs; a straight narrow section of d_c = {d_c:g} um from x = {x0:g} to {x1:g} um "
             f"(l = {l_narrow:g} um). Run: {st}; {runs.wall_seconds(d, WHO):.0f} s wall. Made by {version or '?'}.", "",
             "Rear depth: the cell's rear point on its axis minus the rearmost point of its rim (nodes at >= 0.8 "
             "of the largest distance from the axis), along the flow; > 0: rear concave (parachute), < 0: convex "
             "(bullet).", "",
             "| cell | max DI | at t (ms) | mean v in the narrow section (mm/s) | rear depth on entry (um) | "
             "rear depth at the end (um) | sign changes at t (ms) |",
             "|---|---|---|---|---|---|---|"]
    for c, s in sorted(cells.items()):
        t, x, di, rd = s["time_ms"], s["x_um"], s["DI"], s["rear_depth_um"]
        k = max(range(len(di)), key=lambda i: di[i])
        inside = [v * 1e3 for v, xx in zip(s["vx_m_per_s"], x) if x0 <= xx <= x1]
        v_in = f"{sum(inside) / len(inside):.3f}" if inside else "- (not inside)"
        entry = next((r for r, xx in zip(rd, x) if xx >= x0), math.nan)
        changes = ", ".join(f"{tc:.4f}" for tc in sign_changes(t, rd)) or "none"
        lines.append(f"| {c} | {di[k]:.4f} | {t[k]:.4f} | {v_in} | {entry:.3f} | {rd[-1]:.3f} | {changes} |")

    frames = runs.cell_frames(d, WHO)
    if not frames:
        raise SystemExit(f"{WHO}: {d}/cells.pvd: no shapes")
    n = max(1, min(a.frames, len(frames)))
    pick = [frames[round(k * (len(frames) - 1) / max(1, n - 1))] for k in range(n)]
    wall = os.path.join(d, "wall.vtp")
    wall_pts, wall_tris, _ = runs.surface(wall, WHO) if os.path.exists(wall) else (None, None, None)

    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    lines += ["", "Frames of s5_frames.png (each cell's centre relative to the narrow section's start, its rear "
              "depth and the shape it says):", "", "| t (ms) | cell | x - narrow start (um) | rear depth (um) | shape |",
              "|---|---|---|---|---|"]
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.6 * n + 0.6), sharex=True, squeeze=False)
    for ax, (tf, path) in zip(axes[:, 0], pick):
        pts, tris, cid = runs.surface(path, WHO, "cell_id")
        z = float(pts[:, 2].mean())
        if wall_pts is not None:
            ax.add_collection(LineCollection(runs.section(wall_pts, wall_tris, z).reshape(-1, 2, 2), colors="0.55",
                                             linewidths=0.8))
        for c, s in sorted(cells.items()):
            sel = np.flatnonzero(cid == c)
            if sel.size == 0:
                continue
            remap = -np.ones(len(pts), dtype=int)
            remap[sel] = np.arange(sel.size)
            keep = np.all(remap[tris] >= 0, axis=1)
            cp, ct = pts[sel], remap[tris[keep]]
            ax.add_collection(LineCollection(runs.section(cp, ct, float(cp[:, 2].mean())).reshape(-1, 2, 2),
                                             colors=f"C{c - 1}", linewidths=1.2))
            k = min(range(len(s["time_ms"])), key=lambda i: abs(s["time_ms"][i] - tf))
            rd, xc = s["rear_depth_um"][k], s["x_um"][k]
            ax.text(cp[:, 0].min(), cp[:, 1].max() + 0.6, f"{rd:+.2f}", fontsize=7, color=f"C{c - 1}")
            lines.append(f"| {tf:.4f} | {c} | {xc - x0:.2f} | {rd:.3f} | {shape_word(rd)} |")
        ax.axvspan(x0, x1, color="0.9", zorder=-1)
        ax.set_aspect("equal")
        if wall_pts is not None:
            ax.set_ylim(wall_pts[:, 1].min() - 0.5, wall_pts[:, 1].max() + 1.5)
        ax.set_ylabel("y (um)", fontsize=8)
        ax.text(0.995, 0.85, f"t = {tf:.3f} ms", transform=ax.transAxes, fontsize=8, ha="right")
        ax.tick_params(labelsize=7)
    axes[-1, 0].set_xlabel("x (um); shaded: the narrow section; numbers: rear depth (um), > 0 parachute, < 0 bullet")
    starts = [s["x_um"][0] for s in cells.values()]
    axes[-1, 0].set_xlim(min(starts) - 6, x1 + a.past + 8)
    fig.suptitle(f"{title}: side views (section through the cells' axis)", fontsize=9)
    fig.text(0.01, 0.005, version, fontsize=6)
    fig.tight_layout()
    if not os.path.isdir(out):
        try:
            os.makedirs(out)
        except OSError as e:
            raise runs.WriteError(f"{WHO}: {out}: cannot make the output directory ({e.strerror})")
    outputs = runs.Outputs(WHO)
    outputs.figure(os.path.join(out, "s5_frames.png"), fig)

    fig, axs = plt.subplots(1, 3, figsize=(13, 3.8))
    for c, s in sorted(cells.items()):
        axs[0].plot(s["time_ms"], s["DI"], label=f"RBC {c}")
        axs[1].plot(s["time_ms"], [v * 1e3 for v in s["vx_m_per_s"]], label=f"RBC {c}")
        axs[2].plot(s["time_ms"], s["rear_depth_um"], label=f"RBC {c}")
    axs[0].set_ylabel("deformation index DI")
    axs[1].set_ylabel("mean velocity along x (mm/s)")
    axs[2].set_ylabel("rear depth (um): > 0 parachute, < 0 bullet")
    axs[2].axhline(0, color="k", lw=0.6)
    for ax in axs:
        ax.set_xlabel("time (ms)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.text(0.01, 0.01, version, fontsize=7)
    fig.tight_layout()
    with outputs:  # every file renamed into place together; none where anything above failed
        outputs.figure(os.path.join(out, "s5_series.png"), fig)
        outputs.text(os.path.join(out, "s5.csv"), runs.csv_text(rows))
        outputs.text(os.path.join(out, "s5.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out}/s5.csv, s5.md, s5_series.png, s5_frames.png")


if __name__ == "__main__":
    runs.cli(main)
