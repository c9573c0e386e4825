"""Render every output of a flowsolver run as a movie frame with ParaView (pvbatch).

Usage (headless; scripts/make_movie.sh runs it and assembles the frames):
  xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch scripts/render_movie.py RUN_DIR FRAME_DIR [TITLE]
  (PYTHONPATH must hold paraview.simple: build/paraview-python/usr/lib/python3/dist-packages)

The snapshot style of render_snapshot.py (membranes coloured by speed, the wall translucent;
the fluid particles where there are no cells), one colour range for the whole run (the speeds
of every frame), the camera framed on the cells (the box of their positions over the whole run,
so the camera holds still), and on each frame the case (TITLE, default the run directory's
name) and the simulated time. Writes FRAME_DIR/frame_00000.png ... in time order.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paraview.simple import (GetActiveViewOrCreate, GetAnimationScene, OpenDataFile, Render,  # noqa: E402
                             SaveScreenshot, Show, Text)
from pv_style import colour_by, show_wall, white_view  # noqa: E402

SIZE = [1280, 480]


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    run, frames = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else os.path.basename(os.path.normpath(run))
    cells, parts = os.path.join(run, "cells.pvd"), os.path.join(run, "particles.pvd")
    path = cells if os.path.exists(cells) else parts if os.path.exists(parts) else None
    if path is None:
        sys.exit(f"render_movie: {run}: no cells.pvd or particles.pvd")
    os.makedirs(frames, exist_ok=True)
    view = GetActiveViewOrCreate("RenderView")
    white_view(view, SIZE, axes=True)
    show_wall(run, view)
    src = OpenDataFile(path)
    times = list(getattr(src, "TimestepValues", []) or [])
    if not times:
        sys.exit(f"render_movie: {path}: no time steps")
    d = Show(src, view)
    lut = colour_by(d, view, "velocity_m_per_s", "speed (m/s)", "Magnitude")
    # the whole run's speed range and the cells' box over the whole run
    lo, hi = float("inf"), 0.0
    box = [float("inf"), -float("inf")] * 3
    for t in times:
        src.UpdatePipeline(t)
        info = src.GetDataInformation()
        b = info.GetBounds()
        for k in range(3):
            box[2 * k] = min(box[2 * k], b[2 * k])
            box[2 * k + 1] = max(box[2 * k + 1], b[2 * k + 1])
        r = src.PointData["velocity_m_per_s"].GetRange(-1)
        lo, hi = min(lo, r[0]), max(hi, r[1])
    lut.RescaleTransferFunction(lo, hi if hi > lo else lo + 1e-12)
    label = Text()
    ld = Show(label, view)
    ld.Color = [0, 0, 0]
    ld.FontSize = 14
    ld.WindowLocation = "Upper Left Corner"
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    view.ResetCamera(box)
    cam = view.GetActiveCamera()
    cam.Elevation(20)
    cam.Azimuth(-25)
    view.ResetCamera(box)
    cam.Zoom(1.3)
    for k, t in enumerate(times):
        label.Text = f"{title}    t = {t:.4f} ms"
        scene.AnimationTime = t
        view.ViewTime = t
        Render(view)
        SaveScreenshot(os.path.join(frames, f"frame_{k:05d}.png"), view, ImageResolution=SIZE)
    print(f"render_movie: {len(times)} frames of {path} in {frames} (t = {times[0]:.4f} .. {times[-1]:.4f} ms)")


main()
