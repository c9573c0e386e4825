"""Hostile inputs to the study scripts (issue #32, item 9): s1_summary.py, s3.py, s4.py, s5.py,
s7.py, compare_runs.py, plot_cells.py, plot_profile.py and the run-directory reader runs.py.

Each case runs the script as the pipelines do (a separate /usr/bin/python3) on a synthetic run
directory spoiled in one way (a truncated or non-HDF5 file, a missing dataset, attribute or
column, NaN, columns of unequal length, a scene.toml that does not parse, a non-numeric, NaN,
infinite or negative argument, two spellings of one value, two run directories for one value)
and expects: exit 2 (bad input; 4 for an output that cannot be written), one line on stderr
naming the file and the item, no traceback, and no report file written."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SCRIPTS = os.path.join(ROOT, "scripts")


def script(name):
    """A study script where it lives now: pipelines/<study>/<name>.py (after the move) or scripts/."""
    study = name.split("_")[0]
    for p in (os.path.join(ROOT, "pipelines", study, f"{name}.py"), os.path.join(SCRIPTS, f"{name}.py")):
        if os.path.exists(p):
            return p
    raise FileNotFoundError(name)


def run(name, *args, cwd=None, timeout=120):
    # RBC_READ_TIMEOUT_S: runs.py's limit on a child reading one file (60 s) made short for the tests
    env = dict(os.environ, PYTHONPATH=SCRIPTS, MPLBACKEND="Agg", RBC_READ_TIMEOUT_S="10")
    p = subprocess.run([sys.executable, script(name), *map(str, args)], capture_output=True, text=True, env=env,
                       cwd=cwd, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def files(d):
    return sorted(os.path.relpath(os.path.join(r, n), d) for r, _, ns in os.walk(d) for n in ns)


# ---------------------------------------------------------------------------------------------
# synthetic run directories

CELLS_HEADER = "time_ms,cell,x_um,vx_m_per_s,DI,A_over_A0,V_over_Vrest,wrong_side,rear_depth_um,E_total_J," \
               "Eb_over_Kb_um,E_bending_J"


def cells_csv(d, n=6, cells=(1,), nan_at=None, lines=None):
    rows = []
    for k in range(n):
        for c in cells:
            v = [0.1 * k, c, 20 + 2.0 * k - 4 * (c - 1), 1e-3, 1.0 + 0.05 * k, 1.0, 1.0, 0, 0.1 * (k - 2),
                 (1 + k) * 1e-18, 0.1 * k, 1e-18 * (1 + 0.1 * k)]
            rows.append(",".join(str(x) for x in v))
    if nan_at is not None:
        r = rows[nan_at].split(",")
        r[4] = "nan"
        rows[nan_at] = ",".join(r)
    with open(os.path.join(d, "cells.csv"), "w") as f:
        f.write("# flowsolver per-cell diagnostics; rbcflow 0.1.0 (git test)\n" + CELLS_HEADER + "\n")
        f.write("\n".join(lines if lines is not None else rows) + "\n")
    return rows


SCENE = "[capillary]\nconstriction_x = 30.0\nnarrow_length = 10.0\nconstriction_diameter = 4.0\n"


def flow_dir(d, n=6, cells=(1,), done="finished", scene=SCENE):
    os.makedirs(d)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write(scene)
    cells_csv(d, n, cells)
    if done:
        with open(os.path.join(d, "done"), "w") as f:
            f.write(done + "\n")
    with open(os.path.join(d, "wall_seconds"), "w") as f:
        f.write("12.5 0\n")
    with open(os.path.join(d, "cell_events.csv"), "w") as f:
        f.write("# flowsolver cell events\ncell,x_path_um,t_narrowest_ms,t_outlet_ms,t_blocked_ms\n1,6,0.25,-1,-1\n")
    with h5py.File(os.path.join(d, "flow.h5"), "w") as h:
        g = h.create_group("timeseries")
        t = np.linspace(0, 0.1 * (n - 1), n)
        g["time"], g["dt"], g["max_density_error"], g["viscous_bound"] = t, np.full(n, 1e-3), np.full(n, 0.01), \
            np.full(n, 0.2)
        h.attrs["version"] = b"rbcflow test"
    return d


def shear_dir(d, tau=2.0, rate=2000.0, n=41, cells=(1,)):
    os.makedirs(d, exist_ok=True)
    with h5py.File(os.path.join(d, "cells.h5"), "w") as h:
        h.attrs["shear_rate_per_s"], h.attrs["shear_stress_Pa"], h.attrs["version"] = rate, tau, b"rbcflow test"
        t = np.repeat(np.linspace(0, 2.0, n), len(cells))
        g = h.create_group("cells")
        g["time"], g["cell"] = t, np.tile(np.array(cells, dtype=float), n)
        g["DI"] = 2.0 + 0.001 * np.sin(t)
        g["velocity_x"] = np.full(t.size, 1e-3)
        e = h.create_group("events")
        e["t_narrowest"] = np.full(len(cells), -1.0)
    return d


STRETCH_HEAD = ("# stretch (S7) force-extension; rbcflow 0.1.0 (git test); membrane m.h5 (sha256 ab); bead nodes "
                "5 + 5; lattice shear modulus mu = 5.3e-06 N/m; linear estimate d(axial)/dF = 0.1 um/pN; energies in J\n"
                "force_pN,axial_um,transverse_um,bead_distance_um,A_over_A0,V_over_V0,total_J,evaluations,"
                "max_residual_pN,stop_reason\n")


def stretch_dir(d, rows=None, head=STRETCH_HEAD):
    os.makedirs(d)
    if rows is None:
        rows = [f"{f},{7.9 + 0.05 * f},{7.9 - 0.02 * f},{7 + 0.05 * f},1.0,1.0,1e-18,100,0.001,\"converged\""
                for f in (0, 20, 40, 60)]
    with open(os.path.join(d, "stretch.csv"), "w") as f:
        f.write(head + "\n".join(rows) + "\n")
    return d


def vtp(path, n=40):
    """A small triangle strip as flowsolver writes its membranes (VTK XML, appended raw data, zlib),
    with a point field cell_id."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.random.default_rng(1).normal(size=(n, 3)), deep=True))
    tris = vtkCellArray()
    for k in range(n - 2):
        tris.InsertNextCell(3, [k, k + 1, k + 2])
    pd = vtkPolyData()
    pd.SetPoints(pts)
    pd.SetPolys(tris)
    a = numpy_to_vtk(np.ones(n), deep=True)
    a.SetName("cell_id")
    pd.GetPointData().AddArray(a)
    w = vtkXMLPolyDataWriter()
    w.SetFileName(path)
    w.SetInputData(pd)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    if not w.Write():
        raise OSError(path)


def rewrite(path, old, new):
    with open(path) as f:
        text = f.read()
    assert old in text, (path, old)
    with open(path, "w") as f:
        f.write(text.replace(old, new, 1))


def truncate(path):
    size = os.path.getsize(path)
    with open(path, "r+b") as f:
        f.truncate(size // 2)


def spoil_float_types(path):
    """Every IEEE double's datatype message in an HDF5 file given an exponent size of 140 bits:
    h5py then raises ValueError (not OSError) on the first attribute or dataset it reads."""
    double = b"\x11\x20\x3f\x00\x08\x00\x00\x00\x00\x00\x40\x00\x34\x0b\x00\x34\xff\x03\x00\x00"
    with open(path, "rb") as f:
        data = f.read()
    assert double in data, path
    with open(path, "wb") as f:
        f.write(data.replace(double, double[:13] + b"\x8c" + double[14:]))


def h5_edit(path, fn):
    with h5py.File(path, "r+") as h:
        fn(h)


class Base(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def refused(self, res, *needles, code=2, before=None, where=None):
        rc, out, err = res
        msg = f"rc {rc}\nstdout: {out[-800:]}\nstderr: {err[-1500:]}"
        self.assertNotIn("Traceback", err, msg)
        self.assertEqual(rc, code, msg)
        self.assertEqual(len(err.strip().splitlines()), 1, msg)
        for n in needles:
            self.assertIn(n, err, msg)
        if before is not None:
            self.assertEqual(files(where), before, "files were written or left behind")


# ---------------------------------------------------------------------------------------------


def membrane_h5(path, stretching="harmonic", K_S=1e-6, mu0=None, A0=4 * math.pi * 9.0):
    """A membrane file's moduli and reference attributes as s1_case.py reads them (R = 3 um)."""
    with h5py.File(path, "w") as h:
        m = h.create_group("moduli")
        m.attrs["stretching"] = stretching.encode()
        m.attrs["K_S_N_per_m"] = K_S
        if mu0 is not None:
            m.attrs["mu0_N_per_m"] = mu0
        h.create_group("reference").attrs["A0_um2"] = A0
    return path


class S1Case(Base):
    def setUp(self):
        super().setUp()
        self.m = membrane_h5(os.path.join(self.tmp, "m.h5"))
        self.scene = os.path.join(self.tmp, "s.toml")
        with open(self.scene, "w") as f:
            f.write("[fluid]\nplasma_viscosity = 0.002\n")

    def test_good(self):
        # harmonic: mu = sqrt(3) K_S / 4 = 0.4330 uN/m; R = 3 um; tau = Ca mu / R; eta_i = lambda eta_o
        rc, out, err = run("s1_case", self.m, self.scene, 0.1, 5)
        self.assertEqual(rc, 0, err)
        self.assertEqual(out.strip(), "--set channel.shear_stress=0.01443375673 --set fluid.cytoplasm_viscosity=0.01")
        membrane_h5(self.m, "wlc-pow", mu0=6.3e-6)  # wlc-pow: mu0; the scene's default eta_o 0.001 Pa s
        with open(self.scene, "w") as f:
            f.write("[sph]\ndp = 0.5\n")
        rc, out, err = run("s1_case", self.m, self.scene, 1, 0.2)
        self.assertEqual((rc, out.strip()), (0, "--set channel.shear_stress=2.1 --set fluid.cytoplasm_viscosity=0.0002"), err)

    def test_bad_input(self):
        self.refused(run("s1_case", self.m, self.scene, "nan", 5), "CA", "finite positive")
        self.refused(run("s1_case", self.m, self.scene, 0.1, 0), "LAMBDA")
        self.refused(run("s1_case", os.path.join(self.tmp, "none.h5"), self.scene, 0.1, 5), "none.h5")
        self.refused(run("s1_case", self.m, self.scene, 0.1), "expected MEMBRANE_H5 SCENE_TOML CA LAMBDA")
        with open(self.scene, "w") as f:
            f.write("[fluid\n")
        self.refused(run("s1_case", self.m, self.scene, 0.1, 5), "s.toml", "cannot read the scene")
        with open(self.scene, "w") as f:
            f.write("[fluid]\nplasma_viscosity = -1.0\n")
        self.refused(run("s1_case", self.m, self.scene, 0.1, 5), "fluid.plasma_viscosity")
        membrane_h5(self.m, "springs")
        with open(self.scene, "w") as f:
            f.write("")
        self.refused(run("s1_case", self.m, self.scene, 0.1, 5), "moduli/stretching", "springs")
        membrane_h5(self.m, A0=float("nan"))
        self.refused(run("s1_case", self.m, self.scene, 0.1, 5), "A0_um2")

    def test_summary_by_capillary_number(self):
        # runs with their scene (viscosities, membrane file): Ca and lambda in the table, the
        # measures against Ca in s1_ca_ca.png; two runs at one stress but two lambdas are two cases
        dirs = []
        for tau, lam in ((0.0144, 0.2), (0.0144, 5.0), (0.0433, 5.0)):
            d = shear_dir(os.path.join(self.tmp, f"c_{tau}_{lam}"), tau, tau / 0.001)
            with open(os.path.join(d, "scene.toml"), "w") as f:
                f.write(f"[fluid]\nplasma_viscosity = 0.001\ncytoplasm_viscosity = {0.001 * lam}\n\n"
                        f"[cells]\nmembrane_file = \"{self.m}\"\n")
            dirs.append(d)
        prefix = os.path.join(self.tmp, "s1_ca")
        rc, out, err = run("s1_summary", prefix, *dirs)
        self.assertEqual(rc, 0, err)
        md = open(f"{prefix}.md").read()
        self.assertIn("| 0.0144 | 0.0998 | 0.2 |", md)  # Ca = tau R / mu = 0.0144 x 3e-6 / 0.433e-6
        self.assertIn("| 0.0433 | 0.3 | 5 |", md)
        self.assertTrue(os.path.getsize(f"{prefix}_ca.png") > 0)


class S1(Base):
    def setUp(self):
        super().setUp()
        self.a = shear_dir(os.path.join(self.tmp, "tau_2"), 2.0)
        self.b = shear_dir(os.path.join(self.tmp, "tau_4"), 4.0, 4000.0)
        self.prefix = os.path.join(self.tmp, "s1")

    def check(self, *needles, code=2, dirs=None):
        before = files(self.tmp)
        self.refused(run("s1_summary", self.prefix, *(dirs or [self.a, self.b])), *needles, code=code,
                     before=before, where=self.tmp)

    def test_good(self):
        rc, out, err = run("s1_summary", self.prefix, self.a, self.b)
        self.assertEqual(rc, 0, err)
        for ext in ("csv", "md", "png"):
            self.assertTrue(os.path.getsize(f"{self.prefix}.{ext}") > 0)
        self.assertFalse([n for n in os.listdir(self.tmp) if "tmp" in n])

    def test_tank_treading_columns(self):
        # a run made since flowsolver measures tank-treading: its /events verdict and means are
        # reported (f / shear rate = |rate| / (2 pi shear rate)); an earlier run's row says so
        def verdict(h):
            e = h["events"]
            e.attrs["tank_treading_verdict"], e.attrs["tank_treading_steady"] = b"steady", 1.0
            e.attrs["tank_treading_periods"], e.attrs["tank_treading_rate_rad_per_ms"] = 4.5, -0.8 * math.pi
            e.attrs["L_over_W_xz_mean"], e.attrs["inclination_xy_deg_mean"] = 2.25, 14.0
        h5_edit(os.path.join(self.b, "cells.h5"), verdict)
        rc, out, err = run("s1_summary", self.prefix, self.a, self.b)
        self.assertEqual(rc, 0, err)
        md = open(f"{self.prefix}.md").read()
        self.assertIn("| 2.250 | 14.00 | 0.1000 | 4.50 | steady |", md)  # 0.8 pi / (2 pi 4 per ms)
        self.assertIn("not measured (earlier version)", md)
        # a non-finite mean is refused with the attribute's name
        h5_edit(os.path.join(self.b, "cells.h5"), lambda h: h["events"].attrs.__setitem__("L_over_W_xz_mean", math.nan))
        self.check("tau_4/cells.h5", "events/L_over_W_xz_mean")

    def test_argument_count(self):
        self.assertEqual(run("s1_summary")[0], 2)
        self.assertEqual(run("s1_summary", self.prefix)[0], 2)

    def test_missing_file(self):
        os.remove(os.path.join(self.a, "cells.h5"))
        self.check("tau_2/cells.h5")

    def test_missing_dir(self):
        self.check("tau_8", dirs=[self.a, os.path.join(self.tmp, "tau_8")])

    def test_not_hdf5(self):
        with open(os.path.join(self.a, "cells.h5"), "w") as f:
            f.write("not hdf5\n")
        self.check("tau_2/cells.h5", "HDF5")

    def test_truncated(self):
        truncate(os.path.join(self.a, "cells.h5"))
        self.check("tau_2/cells.h5")

    def test_corrupted_metadata(self):
        # found by flipping bytes: h5py raised ValueError / RuntimeError (a traceback), libhdf5 even
        # SIGSEGV; the file is now read through once in a child process first
        spoil_float_types(os.path.join(self.a, "cells.h5"))
        self.check("tau_2/cells.h5", "HDF5")

    def test_missing_attribute(self):
        h5_edit(os.path.join(self.a, "cells.h5"), lambda h: h.attrs.__delitem__("shear_stress_Pa"))
        self.check("tau_2/cells.h5", "shear_stress_Pa")

    def test_nan_attribute(self):
        h5_edit(os.path.join(self.a, "cells.h5"), lambda h: h.attrs.__setitem__("shear_rate_per_s", math.nan))
        self.check("tau_2/cells.h5", "shear_rate_per_s")

    def test_missing_dataset(self):
        h5_edit(os.path.join(self.a, "cells.h5"), lambda h: h.__delitem__("cells/DI"))
        self.check("tau_2/cells.h5", "cells/DI")

    def test_text_attribute(self):
        h5_edit(os.path.join(self.a, "cells.h5"), lambda h: h.attrs.__setitem__("shear_stress_Pa", "abc"))
        self.check("tau_2/cells.h5", "shear_stress_Pa")

    def test_group_is_a_dataset(self):
        def spoil(h):
            del h["cells"]
            h["cells"] = np.zeros(3)
        h5_edit(os.path.join(self.a, "cells.h5"), spoil)
        self.check("tau_2/cells.h5", "cells/time")

    def test_unstable_run(self):
        with open(os.path.join(self.a, "done"), "w") as f:
            f.write("unstable\n")
        self.check("tau_2/done", "unstable")

    def test_nan_in_dataset(self):
        def spoil(h):
            di = h["cells/DI"][...]
            di[3] = math.nan
            h["cells/DI"][...] = di
        h5_edit(os.path.join(self.a, "cells.h5"), spoil)
        self.check("tau_2/cells.h5", "cells/DI")

    def test_unequal_lengths(self):
        def spoil(h):
            di = h["cells/DI"][...]
            del h["cells/DI"]
            h["cells/DI"] = di[:-3]
        h5_edit(os.path.join(self.a, "cells.h5"), spoil)
        self.check("tau_2/cells.h5", "cells/DI")

    def test_no_cell_1(self):
        shutil.rmtree(self.a)
        shear_dir(self.a, 2.0, cells=(2,))
        self.check("tau_2/cells.h5", "cell 1")

    def test_one_stress_twice(self):
        c = shear_dir(os.path.join(self.tmp, "tau_2.0"), 2.0)
        self.check("tau_2/cells.h5", "tau_2.0/cells.h5", dirs=[self.a, self.b, c])

    def test_one_directory_twice(self):
        self.check("tau_2", dirs=[self.a, self.b, self.a + "/"])

    def test_unwritable_output(self):
        before = files(self.tmp)
        self.refused(run("s1_summary", os.path.join(self.tmp, "nowhere", "s1"), self.a), "nowhere", code=4,
                     before=before, where=self.tmp)


class S3(Base):
    def setUp(self):
        super().setUp()
        flow_dir(os.path.join(self.tmp, "l1_3.4"))
        flow_dir(os.path.join(self.tmp, "l1_11.4"))

    def check(self, *needles, args=(), l1s="3.4 11.4"):
        before = files(self.tmp)
        self.refused(run("s3", "--study", self.tmp, "--l1s", l1s, *args), *needles, before=before, where=self.tmp)

    def test_good(self):
        rc, out, err = run("s3", "--study", self.tmp, "--l1s", "3.4 11.4")
        self.assertEqual(rc, 0, err)

    def test_bad_lists(self):
        for l1s, needle in (("3.4 abc", "abc"), ("3.4 nan", "nan"), ("3.4 inf", "inf"), ("3.4 -2", "-2"),
                            ("3.4 3.40", "3.40"), ("", "l1")):
            with self.subTest(l1s=l1s):
                self.check(needle, l1s=l1s)

    def test_bad_past(self):
        for v in ("nan", "inf", "-1", "x"):
            with self.subTest(past=v):
                self.check("past", args=("--past", v))

    def test_no_study(self):
        before = files(self.tmp)
        self.refused(run("s3", "--study", os.path.join(self.tmp, "typo"), "--l1s", "3.4"), "typo", before=before,
                     where=self.tmp)

    def test_no_runs(self):
        # an empty study directory (make not run, or the wrong one): not a report of "missing" rows
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(os.path.join(empty, "l1_3.4"))
        before = files(self.tmp)
        self.refused(run("s3", "--study", empty, "--l1s", "3.4 11.4"), "empty", "no run", before=before,
                     where=self.tmp)

    def test_alias_directory(self):
        flow_dir(os.path.join(self.tmp, "l1_3.40"))
        self.check("l1_3.40", "l1_3.4")

    def test_short_row(self):
        d = os.path.join(self.tmp, "l1_3.4")
        rows = cells_csv(d)
        rows[2] = ",".join(rows[2].split(",")[:4])
        cells_csv(d, lines=rows)
        self.check("l1_3.4/cells.csv", "line 5")

    def test_nan_value(self):
        cells_csv(os.path.join(self.tmp, "l1_3.4"), nan_at=3)
        self.check("l1_3.4/cells.csv", "line 6", "DI")

    def test_empty_cells(self):
        open(os.path.join(self.tmp, "l1_3.4", "cells.csv"), "w").close()
        self.check("l1_3.4/cells.csv")

    def test_scene_values(self):
        for bad in ("constriction_x = nan", "constriction_x = \"30\"", "constriction_x = true",
                    "constriction_x = inf", "[capillary"):
            with self.subTest(scene=bad):
                with open(os.path.join(self.tmp, "l1_3.4", "scene.toml"), "w") as f:
                    f.write(f"[capillary]\n{bad}\n" if "=" in bad else bad + "\n")
                self.check("l1_3.4/scene.toml")

    def test_column_twice(self):
        rewrite(os.path.join(self.tmp, "l1_3.4", "cells.csv"), "time_ms,cell,x_um,", "time_ms,cell,DI,")
        self.check("l1_3.4/cells.csv", "DI twice")

    def test_times_out_of_order(self):
        d = os.path.join(self.tmp, "l1_3.4")
        rows = cells_csv(d)
        rows[2], rows[3] = rows[3], rows[2]
        cells_csv(d, lines=rows)
        self.check("l1_3.4/cells.csv", "line 6", "time_ms")

    def test_done_garbage(self):
        with open(os.path.join(self.tmp, "l1_3.4", "done"), "w") as f:
            f.write("fin\n")
        self.check("l1_3.4/done")

    def test_line_breaks_in_a_message(self):
        # what a file or an argument holds is shown on the one line, its line breaks escaped
        with open(os.path.join(self.tmp, "l1_3.4", "done"), "w") as f:
            f.write("finished\nnan\x0b\n")
        self.check("l1_3.4/done", "finished\\nnan")
        os.remove(os.path.join(self.tmp, "l1_3.4", "done"))
        self.check("l1s", l1s="3.4\nx")


class S4(Base):
    def setUp(self):
        super().setUp()
        for f in ("1", "10"):
            flow_dir(os.path.join(self.tmp, f"kb_{f}"), cells=(1, 2))
            flow_dir(os.path.join(self.tmp, f"rest_kb_{f}"), cells=(1, 2))

    def check(self, *needles, args=(), factors="1 10"):
        before = files(self.tmp)
        self.refused(run("s4", "--study", self.tmp, "--factors", factors, *args), *needles, before=before,
                     where=self.tmp)

    def test_good(self):
        rc, out, err = run("s4", "--study", self.tmp, "--factors", "1 10")
        self.assertEqual(rc, 0, err)

    def test_bad_lists(self):
        for factors, needle in (("1 x", "x"), ("1 nan", "nan"), ("1 0", "0"), ("1 1.0", "1.0"), ("1 1e0", "1e0")):
            with self.subTest(factors=factors):
                self.check(needle, factors=factors)

    def test_bad_numbers(self):
        for opt, v in (("--past", "nan"), ("--rest-time", "-1"), ("--rest-time", "inf"), ("--frame-times", "0.1 x"),
                       ("--frame-times", "0.1 nan")):
            with self.subTest(opt=opt, v=v):
                self.check(opt.lstrip("-"), args=(opt, v))

    def test_no_runs(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        before = files(self.tmp)
        self.refused(run("s4", "--study", empty, "--factors", "1 10"), "empty", "no flow run", before=before,
                     where=self.tmp)

    def test_alias_directory(self):
        flow_dir(os.path.join(self.tmp, "kb_1.0"), cells=(1, 2))
        self.check("kb_1.0", "kb_1")

    def test_nan_energy(self):
        d = os.path.join(self.tmp, "kb_10")
        rows = cells_csv(d, cells=(1, 2))
        r = rows[4].split(",")
        r[-1] = "nan"
        rows[4] = ",".join(r)
        cells_csv(d, lines=rows)
        self.check("kb_10/cells.csv", "line 7", "E_bending_J")

    def test_wall_seconds_garbage(self):
        with open(os.path.join(self.tmp, "kb_1", "wall_seconds"), "w") as f:
            f.write("12.5 0\nabc 0\n")
        self.check("kb_1/wall_seconds", "line 2")

    def test_missing_column(self):
        rewrite(os.path.join(self.tmp, "rest_kb_1", "cells.csv"), "Eb_over_Kb_um,", "Eb_over_Kb,")
        self.check("rest_kb_1/cells.csv", "Eb_over_Kb_um")


class S5(Base):
    def setUp(self):
        super().setUp()
        self.d = flow_dir(os.path.join(self.tmp, "run"), cells=(1, 2))
        with open(os.path.join(self.d, "cells.pvd"), "w") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="Collection"><Collection>\n'
                    '<DataSet timestep="0" file="cells_000000.vtp"/>\n</Collection></VTKFile>\n')

    def check(self, *needles, args=(), run_dir=None):
        before = files(self.tmp)
        self.refused(run("s5", "--run", run_dir or self.d, *args), *needles, before=before, where=self.tmp)

    def test_good(self):
        vtp(os.path.join(self.d, "cells_000000.vtp"))
        rc, out, err = run("s5", "--run", self.d)
        self.assertEqual(rc, 0, err)
        for name in ("s5.csv", "s5.md", "s5_series.png", "s5_frames.png"):
            self.assertTrue(os.path.getsize(os.path.join(self.tmp, name)) > 0, name)
        self.assertFalse([n for n in os.listdir(self.tmp) if "tmp" in n])

    def test_bad_numbers(self):
        for opt, v in (("--past", "nan"), ("--past", "-inf"), ("--frames", "0"), ("--frames", "-3"),
                       ("--frames", "x")):
            with self.subTest(opt=opt, v=v):
                self.check(opt.lstrip("-"), args=(opt, v))

    def test_no_run(self):
        self.check("nothere", run_dir=os.path.join(self.tmp, "nothere"))

    def test_scene_key_missing(self):
        rewrite(os.path.join(self.d, "scene.toml"), "narrow_length = 10.0\n", "")
        self.check("run/scene.toml", "capillary.narrow_length")

    def test_unequal_columns(self):
        rows = cells_csv(self.d, cells=(1, 2))
        cells_csv(self.d, lines=rows + ["0.9,1,1,1"])
        self.check("run/cells.csv", "line")

    def test_pvd_nan_time(self):
        rewrite(os.path.join(self.d, "cells.pvd"), 'timestep="0"', 'timestep="nan"')
        self.check("run/cells.pvd")

    def test_vtp_missing(self):
        self.check("run/cells_000000.vtp", "missing")

    def test_vtp_garbage(self):
        with open(os.path.join(self.d, "cells_000000.vtp"), "w") as f:
            f.write("<VTKFile garbage")
        self.check("run/cells_000000.vtp", "VTK")

    def test_vtp_that_crashes_vtk(self):
        # one byte gone before the last array: VTK reads a block size from compressed data and
        # dies (SIGSEGV or std::bad_alloc) inside the reader; the script must refuse, not crash
        import re
        path = os.path.join(self.d, "cells_000000.vtp")
        vtp(path)
        with open(path, "rb") as f:
            data = f.read()
        start = data.index(b"_", data.index(b"<AppendedData")) + 1
        at = start + max(int(x) for x in re.findall(rb'offset="(\d+)"', data)) - 1
        with open(path, "wb") as f:
            f.write(data[:at] + data[at + 1:])
        self.check("run/cells_000000.vtp", "VTK")

    def test_pvd_no_file(self):
        rewrite(os.path.join(self.d, "cells.pvd"), ' file="cells_000000.vtp"', "")
        self.check("run/cells.pvd")


class S7(Base):
    def setUp(self):
        super().setUp()
        for f in ("1", "5"):
            stretch_dir(os.path.join(self.tmp, f"ks_{f}"))

    def check(self, *needles, factors="1 5"):
        before = files(self.tmp)
        self.refused(run("s7", "--study", self.tmp, "--factors", factors), *needles, before=before, where=self.tmp)

    def spoil(self, rows=None, head=STRETCH_HEAD):
        shutil.rmtree(os.path.join(self.tmp, "ks_5"))
        stretch_dir(os.path.join(self.tmp, "ks_5"), rows, head)

    def test_good(self):
        rc, out, err = run("s7", "--study", self.tmp, "--factors", "1 5")
        self.assertEqual(rc, 0, err)
        self.assertFalse([n for n in os.listdir(self.tmp) if "tmp" in n])

    def test_bad_lists(self):
        for factors, needle in (("1 x", "x"), ("1 nan", "nan"), ("1 -5", "-5"), ("1 1.0", "1.0")):
            with self.subTest(factors=factors):
                self.check(needle, factors=factors)

    def test_missing_table(self):
        os.remove(os.path.join(self.tmp, "ks_5", "stretch.csv"))
        self.check("ks_5/stretch.csv")

    def test_missing_study(self):
        before = files(self.tmp)
        self.refused(run("s7", "--study", os.path.join(self.tmp, "typo"), "--factors", "1"), "typo", before=before,
                     where=self.tmp)

    def test_alias_directory(self):
        stretch_dir(os.path.join(self.tmp, "ks_5.0"))
        self.check("ks_5.0", "ks_5")

    def test_short_row(self):
        rows = [f"{f},{7.9 + 0.05 * f},{7.9 - 0.02 * f},7,1.0,1.0,1e-18,100,0.001,\"converged\"" for f in (0, 20, 40)]
        rows[1] = "20,9.0,7.5"
        self.spoil(rows)
        self.check("ks_5/stretch.csv", "line 4")

    def test_nan_value(self):
        rows = [f"{f},{7.9 + 0.05 * f},{7.9 - 0.02 * f},7,1.0,1.0,1e-18,100,0.001,\"converged\"" for f in (0, 20, 40)]
        rows[2] = rows[2].replace(",1.0,1.0,", ",nan,1.0,")
        self.spoil(rows)
        self.check("ks_5/stretch.csv", "line 5", "A_over_A0")

    def test_one_row(self):
        self.spoil(["0,7.9,7.9,7,1.0,1.0,1e-18,100,0.001,\"converged\""])
        self.check("ks_5/stretch.csv", "row")

    def test_missing_column(self):
        self.spoil(head=STRETCH_HEAD.replace("max_residual_pN", "residual"))
        self.check("ks_5/stretch.csv", "max_residual_pN")

    def test_bad_mu(self):
        self.spoil(head=STRETCH_HEAD.replace("mu = 5.3e-06", "mu = abc"))
        self.check("ks_5/stretch.csv", "mu")

    def test_log_not_text(self):
        with open(os.path.join(self.tmp, "ks_5", "shapegen.log"), "wb") as f:
            f.write(b"\xff\xfe biconcave discocyte\n")
        rc, out, err = run("s7", "--study", self.tmp, "--factors", "1 5")
        self.assertEqual(rc, 0, err)
        self.assertIn("| 5 | 5.3 | biconcave |", out)

    def test_force_order(self):
        rows = [f"{f},{7.9 + 0.05 * f},{7.9 - 0.02 * f},7,1.0,1.0,1e-18,100,0.001,\"converged\"" for f in (0, 40, 20)]
        self.spoil(rows)
        self.check("ks_5/stretch.csv", "force_pN")


class S6(Base):
    """s6.py report's reading of a run's cells.h5 (the rest of s6.py: test_s6.py)."""

    def setUp(self):
        super().setUp()
        for d, outcome, t in (("3.8", "passed", 0.5), ("2.8", "blocked", -1.0)):
            out = os.path.join(self.tmp, "p_1000", f"d_{d}")
            os.makedirs(out)
            with open(os.path.join(out, "done"), "w") as f:
                f.write("finished\n")
            with h5py.File(os.path.join(out, "cells.h5"), "w") as h:
                h.attrs["version"] = "test-1"
                ev = h.create_group("events")
                ev.attrs["outcome"] = outcome
                ev.attrs["passage_limit_diameter_um"] = 2.724
                ev["t_outlet"] = np.array([t, -1.0])

    def check(self, *needles):
        before = files(self.tmp)
        self.refused(run("s6", "report", "--study", self.tmp, "--pressures", "1000"), *needles, before=before,
                     where=self.tmp)

    def test_corrupted_metadata(self):
        spoil_float_types(os.path.join(self.tmp, "p_1000", "d_3.8", "cells.h5"))
        self.check("d_3.8/cells.h5")

    def test_passed_without_outlet_time(self):
        def spoil(h):
            h["events/t_outlet"][0] = math.nan
        h5_edit(os.path.join(self.tmp, "p_1000", "d_3.8", "cells.h5"), spoil)
        self.check("d_3.8/cells.h5", "t_outlet")


class CompareRuns(Base):
    def setUp(self):
        super().setUp()
        self.a = flow_dir(os.path.join(self.tmp, "a"))
        self.b = flow_dir(os.path.join(self.tmp, "b"))

    def check(self, *needles, args=()):
        before = files(self.tmp)
        self.refused(run("compare_runs", self.a, self.b, "--markdown", os.path.join(self.tmp, "c.md"), *args),
                     *needles, before=before, where=self.tmp)

    def test_good(self):
        rc, out, err = run("compare_runs", self.a, self.b, "--markdown", os.path.join(self.tmp, "c.md"))
        self.assertEqual(rc, 0, err)
        self.assertIn("0.25000 ms", out)

    def test_bad_time(self):
        for v in ("nan", "inf", "-1", "x"):
            with self.subTest(time=v):
                self.check("time", args=("--time", v))

    def test_flow_not_hdf5(self):
        with open(os.path.join(self.b, "flow.h5"), "w") as f:
            f.write("x")
        self.check("b/flow.h5")

    def test_flow_corrupted_metadata(self):
        spoil_float_types(os.path.join(self.b, "flow.h5"))
        self.check("b/flow.h5", "HDF5")

    def test_flow_missing_dataset(self):
        h5_edit(os.path.join(self.b, "flow.h5"), lambda h: h.__delitem__("timeseries/dt"))
        self.check("b/flow.h5", "timeseries/dt")

    def test_flow_unequal_lengths(self):
        def spoil(h):
            del h["timeseries/dt"]
            h["timeseries/dt"] = np.full(3, 1e-3)
        h5_edit(os.path.join(self.b, "flow.h5"), spoil)
        self.check("b/flow.h5", "timeseries/dt")

    def test_flow_nan(self):
        def spoil(h):
            h["timeseries/max_density_error"][2] = math.nan
        h5_edit(os.path.join(self.b, "flow.h5"), spoil)
        self.check("b/flow.h5", "timeseries/max_density_error")

    def test_events_garbage(self):
        with open(os.path.join(self.b, "cell_events.csv"), "w") as f:
            f.write("cell,x_path_um,t_narrowest_ms\n1,6,abc\n")
        self.check("b/cell_events.csv", "t_narrowest_ms")

    def test_cells_truncated(self):
        rows = cells_csv(self.b)
        cells_csv(self.b, lines=rows[:3] + [rows[3][:7]])
        self.check("b/cells.csv", "line 6")


class PlotCells(Base):
    def setUp(self):
        super().setUp()
        self.d = shear_dir(os.path.join(self.tmp, "run"), cells=(1, 2))
        self.png = os.path.join(self.tmp, "c.png")

    def check(self, *needles):
        before = files(self.tmp)
        self.refused(run("plot_cells", self.d, self.png), *needles, before=before, where=self.tmp)

    def test_good(self):
        rc, out, err = run("plot_cells", self.d, self.png)
        self.assertEqual(rc, 0, err)

    def test_argument_count(self):
        self.assertEqual(run("plot_cells", self.d)[0], 2)

    def test_missing(self):
        os.remove(os.path.join(self.d, "cells.h5"))
        self.check("run/cells.h5")

    def test_missing_dataset(self):
        h5_edit(os.path.join(self.d, "cells.h5"), lambda h: h.__delitem__("events/t_narrowest"))
        self.check("run/cells.h5", "events/t_narrowest")

    def test_library_crash(self):
        # the version string's length in the global heap made 2^36: libhdf5 died with SIGSEGV inside
        # the script (found by flipping bytes); now it dies in runs.py's child and the file is refused
        import struct
        path = os.path.join(self.d, "cells.h5")
        with open(path, "rb") as f:
            data = f.read()
        at = data.index(b"rbcflow test")
        if data[at - 8:at] != struct.pack("<Q", 12):
            self.skipTest("this HDF5 library lays the global heap out otherwise")
        with open(path, "wb") as f:
            f.write(data[:at - 8] + struct.pack("<Q", 2 ** 36) + data[at:])
        self.check("run/cells.h5", "HDF5")

    def test_huge_element_size(self):
        # the version string's character size made 0x3a000001 bytes: reading it had allocated ~11 GB
        # and not finished in 120 s; the child's address-space limit makes it fail at once
        path = os.path.join(self.d, "cells.h5")
        with open(path, "rb") as f:
            data = bytearray(f.read())
        at = data.index(b"version\x00") + 8
        if data[at:at + 16] != bytes([25, 1, 0, 0, 16, 0, 0, 0, 16, 0, 0, 0, 1, 0, 0, 0]):
            self.skipTest("this HDF5 library writes the attribute's datatype otherwise")
        data[at + 15] = 58
        with open(path, "wb") as f:
            f.write(bytes(data))
        before = files(self.tmp)
        self.refused(run("plot_cells", self.d, self.png, timeout=60), "run/cells.h5", "HDF5", before=before,
                     where=self.tmp)

    def test_events_short(self):
        def spoil(h):
            del h["events/t_narrowest"]
            h["events/t_narrowest"] = np.full(1, -1.0)
        h5_edit(os.path.join(self.d, "cells.h5"), spoil)
        self.check("run/cells.h5", "events/t_narrowest")

    def test_truncated(self):
        truncate(os.path.join(self.d, "cells.h5"))
        self.check("run/cells.h5")

    def test_unknown_figure_format(self):
        self.png = os.path.join(self.tmp, "c.foo")
        self.check("c.foo", "format")

    def test_unwritable(self):
        self.png = os.path.join(self.tmp, "nowhere", "c.png")
        before = files(self.tmp)
        self.refused(run("plot_cells", self.d, self.png), "nowhere", code=4, before=before, where=self.tmp)


class PlotProfile(Base):
    def setUp(self):
        super().setUp()
        self.prof = os.path.join(self.tmp, "p.csv")
        self.energy = os.path.join(self.tmp, "e.csv")
        with open(self.prof, "w") as f:
            f.write("# shapegen profile\n# diameter_um=7.8 max_thickness_um=2.5 center_thickness_um=1.0 "
                    "dimple_top_um=0.4 dimple_bottom_um=0.4 biconcave=yes\nr_um,top_um,bottom_um,thickness_um\n"
                    + "".join(f"{0.5 * k},{1 - 0.01 * k},{-1 + 0.01 * k},{2 - 0.02 * k}\n" for k in range(8)))
        with open(self.energy, "w") as f:
            f.write("# energy\nevaluation,E_bending,V_over_V0,A_over_A0,max_force\n"
                    + "".join(f"{k + 1},{1e-18 / (k + 1)},1,1,0.1\n" for k in range(5)))
        self.png = os.path.join(self.tmp, "p.png")

    def check(self, *needles):
        before = files(self.tmp)
        self.refused(run("plot_profile", self.prof, self.energy, self.png), *needles, before=before, where=self.tmp)

    def test_good(self):
        rc, out, err = run("plot_profile", self.prof, self.energy, self.png)
        self.assertEqual(rc, 0, err)

    def test_argument_count(self):
        self.assertEqual(run("plot_profile", self.prof)[0], 2)

    def test_missing(self):
        os.remove(self.energy)
        self.check("e.csv")

    def test_missing_meta(self):
        rewrite(self.prof, " biconcave=yes", "")
        self.check("p.csv", "biconcave")

    def test_bad_meta(self):
        rewrite(self.prof, "diameter_um=7.8", "diameter_um=abc")
        self.check("p.csv", "diameter_um")

    def test_missing_column(self):
        rewrite(self.prof, "thickness_um\n", "thick\n")
        self.check("p.csv", "thickness_um")

    def test_short_row(self):
        rewrite(self.energy, "2,5e-19,1,1,0.1\n", "2,5e-19\n")
        self.check("e.csv", "line 4")


if __name__ == "__main__":
    unittest.main()
