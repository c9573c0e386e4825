"""Open a flowsolver run's ParaView files in pvbatch the way a user does and check them.

Usage: pvbatch check_run.py RUN_DIR EXPECTED_STEPS EXPECTED_FLUID_POINTS EXPECTED_MEMBRANE_POINTS
Exits non-zero with a message on the first mismatch.
"""
import sys

from paraview import servermanager as sm
from paraview.simple import OpenDataFile, UpdatePipeline


def fail(msg):
    print("check_run: FAIL:", msg)
    sys.exit(1)


def check(path, steps, points, arrays):
    src = OpenDataFile(path)
    if src is None:
        fail("ParaView cannot open " + path)
    times = list(src.TimestepValues)
    if len(times) != steps:
        fail("%s: %d time steps, expected %d (%s)" % (path, len(times), steps, times))
    for t in (times[0], times[-1]):
        UpdatePipeline(time=t, proxy=src)
        data = sm.Fetch(src)
        if data.GetNumberOfPoints() != points:
            fail("%s at t=%g: %d points, expected %d" % (path, t, data.GetNumberOfPoints(), points))
        pd = data.GetPointData()
        for name, comps in arrays:
            a = pd.GetArray(name)
            if a is None:
                fail("%s: no point array %s" % (path, name))
            if a.GetNumberOfComponents() != comps:
                fail("%s: array %s has %d components, expected %d" % (path, name, a.GetNumberOfComponents(), comps))
    if data.GetFieldData().GetAbstractArray("config") is None:
        fail(path + ": no config field data")
    print("check_run: ok %s: %d steps, %d points, arrays %s" % (path, steps, points, [a for a, _ in arrays]))


def main():
    run, steps, fluid, membrane = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    check(run + "/particles.pvd", steps, fluid,
          [("velocity_m_per_s", 3), ("pressure_Pa", 1), ("density_kg_per_m3", 1), ("species", 1)])
    check(run + "/cells.pvd", steps, membrane,
          [("cell_id", 1), ("velocity_m_per_s", 3), ("force_N", 3), ("energy_density_J_per_m2", 1)])
    w = OpenDataFile(run + "/wall.vtp")
    UpdatePipeline(proxy=w)
    if sm.Fetch(w).GetNumberOfCells() == 0:
        fail("wall.vtp has no triangles")
    print("check_run: all ParaView checks passed")


main()
