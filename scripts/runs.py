"""Reading one flowsolver run directory for the study reports (s3.py, s4.py, s5.py; s1_summary.py,
s7.py, compare_runs.py, plot_cells.py and plot_profile.py use its checked readers too).

A run directory holds what flowsolver writes (cells.csv, cells.h5, flow.h5, cells.pvd +
cells_*.vtp, wall.vtp, scene.toml) and what scripts/flow_run.sh adds (`done`: "finished" or
"unstable"; wall_seconds: one "seconds exit_code" line per try). These files come from runs that
may have been stopped half-way, edited or copied in part, so every read is checked: a missing
file, a file of another format, a missing dataset, attribute, column or key, a value that is
not a finite number, a row with too few fields, columns of unequal length, two directories for
one value. Each is refused with a SystemExit whose message is one line naming the file, the item
(dataset / attribute / column and line / key) and what was expected; `cli` turns it into that
line on stderr and exit 2 (bad input; 4 when an output cannot be written: WriteError), never a
traceback. Reports are written through `Outputs`: every file to a temporary first, then all
renamed, so a refusal leaves no file and no temporary behind.
"""
import argparse
import csv
import io
import math
import os
import sys
import tomllib
import xml.etree.ElementTree as ET

import canon

fmt = canon.fmt  # a case's number as in its directory name: 3.4, 10, 0.1


class WriteError(SystemExit):
    """An output that could not be written (exit 4, as the tools)."""


_BREAKS = "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"  # what str.splitlines breaks at


def one_line(msg):
    """A message as one line: line breaks from file contents or arguments shown escaped (\\n)."""
    return "".join(repr(ch)[1:-1] if ch in _BREAKS else ch for ch in str(msg))


def cli(main, argv=None):
    """Runs main(argv); a refusal (a SystemExit with a message) becomes that message on stderr and
    exit 2 (WriteError: 4). Exits with main's return value otherwise. Temporaries of an Outputs
    not yet renamed are removed on any exit."""
    try:
        try:
            rc = main(argv) if argv is not None else main()
        finally:
            for out in list(_LIVE):
                out._clean()
    except WriteError as e:
        print(one_line(e.code), file=sys.stderr)
        sys.exit(4)
    except KeyboardInterrupt:
        print(f"{os.path.basename(sys.argv[0])}: interrupted (SIGINT)", file=sys.stderr)
        sys.exit(130)
    except SystemExit as e:
        if isinstance(e.code, str):
            print(one_line(e.code), file=sys.stderr)
            sys.exit(2)
        raise
    sys.exit(rc or 0)


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one line on an error (the script, the argument, what was expected), exit 2."""

    def __init__(self, who=None, **kw):  # who None: a sub-command's parser (add_subparsers makes it)
        super().__init__(**kw)
        self.who = who or self.prog

    def error(self, message):
        raise SystemExit(f"{self.who}: {message} (--help for the usage)")


def _number(low, strict, kind):
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or (low is not None and (x <= low if strict else x < low)):
            raise argparse.ArgumentTypeError(f"expected a {kind} number, got '{text}'")
        return x
    return parse


positive = _number(0.0, True, "positive finite")
nonnegative = _number(0.0, False, "finite non-negative")
finite = _number(None, False, "finite")


def positive_int(text):
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got '{text}'")
    return n


def number_list(text, what, who):
    """The positive numbers of a list naming run directories, canonical, each once (canon.numbers)."""
    return canon.numbers(text, what, who)


def times_list(text, what, who):
    """Finite non-negative numbers of a space-separated list (may be empty), each once."""
    out = []
    for tok in text.split():
        try:
            x = float(tok)
        except ValueError:
            x = math.nan
        if not math.isfinite(x) or x < 0:
            raise SystemExit(f"{who}: {what}: expected finite non-negative numbers separated by spaces, got '{tok}' "
                             f"in '{text}'")
        if x in out:
            raise SystemExit(f"{who}: {what}: '{tok}' twice in '{text}': each value once")
        out.append(x)
    return out


def study_dir(study, who):
    if not os.path.isdir(study):
        raise SystemExit(f"{who}: {study}: no such study directory")
    return study


def case_dir(study, prefix, value, who, what):
    """study/<prefix><value> as the pipelines name it (canonical); refuses a second directory whose
    name is another spelling of that value (kb_1 and kb_1.0): its runs would be silently left out."""
    name = prefix + fmt(value)
    try:
        entries = os.listdir(study)
    except OSError as e:
        raise SystemExit(f"{who}: {study}: cannot list the study directory ({e.strerror})")
    for entry in sorted(entries):
        if entry == name or not entry.startswith(prefix):
            continue
        try:
            x = float(entry[len(prefix):])
        except ValueError:
            continue
        if math.isfinite(x) and fmt(x) == fmt(value):
            raise SystemExit(f"{who}: {os.path.join(study, entry)}: another directory for {what} {fmt(value)} "
                             f"(the pipelines name it {name}): one directory per value; rename or remove it")
    return os.path.join(study, name)


def state(d, who=""):
    """missing | unfinished (a checkpoint, no `done`) | unstable | finished; `done` must hold one
    of the last two (flow_run.sh's words)."""
    at = f"{who}: " if who else ""
    done = os.path.join(d, "done")
    if not os.path.exists(done):
        return "unfinished" if os.path.exists(os.path.join(d, "checkpoint.h5")) else "missing"
    try:
        with open(done) as f:
            text = f.read().strip()
    except (OSError, UnicodeDecodeError) as e:
        raise SystemExit(f"{at}{done}: cannot read ({e})")
    if text not in ("finished", "unstable"):
        raise SystemExit(f"{at}{done}: expected 'finished' or 'unstable' (flow_run.sh writes one), "
                         f"got '{text[:40]}'")
    return text


def wall_seconds(d, who=""):
    """Total wall time of every try of the run (s), 0 if none is recorded; a line that is not
    "seconds exit_code" is refused (file and line)."""
    at = f"{who}: " if who else ""
    path = os.path.join(d, "wall_seconds")
    if not os.path.exists(path):
        return 0.0
    total = 0.0
    try:
        with open(path) as f:
            lines = f.readlines()
    except (OSError, UnicodeDecodeError) as e:
        raise SystemExit(f"{at}{path}: cannot read ({e})")
    for n, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            s = float(fields[0])
            int(fields[1])
            ok = len(fields) == 2 and math.isfinite(s) and s >= 0
        except (ValueError, IndexError):
            ok = False
        if not ok:
            raise SystemExit(f"{at}{path} line {n}: expected 'seconds exit_code' (a finite number >= 0 and a whole "
                             f"number), got '{line.strip()[:60]}'")
        total += s
    return total


def scene(d, who):
    path = os.path.join(d, "scene.toml")
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, ValueError) as e:  # ValueError: TOMLDecodeError, UnicodeDecodeError
        raise SystemExit(f"{who}: {path}: cannot read the run's scene ({e})")


def scene_value(sc, key, path, who):
    """sc["a"]["b"] for key "a.b", a finite number (not a string or a boolean); exits naming the
    file and key."""
    v = sc
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            raise SystemExit(f"{who}: {path}/scene.toml: no key {key}")
        v = v[part]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SystemExit(f"{who}: {path}/scene.toml: {key}: expected a finite number, got {v!r}")
    return float(v)


def table(path, who, numeric, what="table"):
    """(comment lines, header, rows, numbers) of a CSV whose '#' comment lines come before its
    header: rows as dicts of the fields (strings), numbers as {column: [float]} for the columns in
    `numeric` (None: every column), each a finite number; every row has the header's number of fields. Each row's
    line number is in rows[k]["#line"]. SystemExit naming the file, the line and the column."""
    try:
        with open(path, newline="") as f:
            lines = [ln[:-1] if ln.endswith("\r") else ln for ln in f.read().split("\n")]  # line n: the n-th \n
    except FileNotFoundError:
        raise SystemExit(f"{who}: {path}: missing (the {what})")
    except (OSError, UnicodeDecodeError) as e:
        raise SystemExit(f"{who}: {path}: cannot read the {what} ({e})")
    comments, header, rows = [], None, []
    numbers = {c: [] for c in numeric or []}
    for n, line in enumerate(lines, start=1):
        if header is None and line.startswith("#"):
            comments.append(line)
            continue
        if not line.strip():
            continue
        try:
            fields = next(csv.reader([line]))
        except csv.Error as e:
            raise SystemExit(f"{who}: {path} line {n}: not a CSV line ({e})")
        if header is None:
            header = fields
            twice = sorted({c for c in header if header.count(c) > 1})
            if twice:
                raise SystemExit(f"{who}: {path} line {n}: column {', '.join(twice)} twice in the header")
            if numeric is None:
                numeric = list(header)
                numbers = {c: [] for c in numeric}
            missing = [c for c in numeric if c not in header]
            if missing:
                raise SystemExit(f"{who}: {path} line {n}: no column {', '.join(missing)} in the header "
                                 f"(expected {', '.join(numeric)}; a file of an older program?)")
            continue
        if len(fields) != len(header):
            raise SystemExit(f"{who}: {path} line {n}: expected {len(header)} fields (the header's), got {len(fields)}"
                             " (a truncated file?)")
        row = dict(zip(header, fields))
        for c in numeric:
            try:
                x = float(row[c])
            except ValueError:
                x = math.nan
            if not math.isfinite(x):
                raise SystemExit(f"{who}: {path} line {n}: column {c}: expected a finite number, got '{row[c]}'")
            numbers[c].append(x)
        row["#line"] = n
        rows.append(row)
    if header is None:
        raise SystemExit(f"{who}: {path}: empty: expected a header line"
                         + (f" with the columns {', '.join(numeric)}" if numeric else ""))
    return comments, header, rows, numbers


def cells(d, who, columns):
    """(version, {cell: {column: [float, ...]}}) from d/cells.csv; `columns` must all be there,
    finite; cells are whole numbers >= 1; each cell's time_ms increases."""
    path = os.path.join(d, "cells.csv")
    comments, _, rows, nums = table(path, who, ["cell", *columns], "cell samples")
    version = ""
    if comments and "rbcflow" in comments[0]:
        version = "rbcflow" + comments[0].split("rbcflow", 1)[1].rstrip()
    out = {}
    for k, r in enumerate(rows):
        c = nums["cell"][k]
        if c != int(c) or c < 1:
            raise SystemExit(f"{who}: {path} line {r['#line']}: column cell: expected a whole number >= 1, "
                             f"got '{r['cell']}'")
        series = out.setdefault(int(c), {col: [] for col in columns})
        if "time_ms" in columns and series["time_ms"] and nums["time_ms"][k] <= series["time_ms"][-1]:
            raise SystemExit(f"{who}: {path} line {r['#line']}: column time_ms: {r['time_ms']} is not after cell "
                             f"{int(c)}'s previous sample ({series['time_ms'][-1]:g}): expected increasing times")
        for col in columns:
            series[col].append(nums[col][k])
    if not out:
        raise SystemExit(f"{who}: {path}: no samples")
    return version, out


def cell_frames(d, who):
    """[(time_ms, file)] of d/cells.pvd, in time order."""
    path = os.path.join(d, "cells.pvd")
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise SystemExit(f"{who}: {path}: cannot read the shape index ({e})")
    frames = []
    for k, e in enumerate(root.iter("DataSet"), start=1):
        t, name = e.get("timestep"), e.get("file")
        try:
            x = float(t)
        except (TypeError, ValueError):
            x = math.nan
        if not math.isfinite(x) or not name:
            raise SystemExit(f"{who}: {path}: DataSet {k}: expected a finite timestep and a file, got "
                             f"timestep={t!r} file={name!r}")
        if any(x == f[0] for f in frames):
            raise SystemExit(f"{who}: {path}: DataSet {k}: timestep {t} twice")
        frames.append((x, os.path.join(d, name)))
    return sorted(frames)


# ---------------------------------------------------------------------------------------------
# HDF5 (flowsolver's cells.h5 and flow.h5)


def _first_line(e):
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


def _h5_walk(path, conn):
    """In a child process (h5_file): open path and read every attribute and dataset; sends None or
    the error. libhdf5 can crash the process on a corrupted file (SIGSEGV on a bad address): that
    kills the child, not the report."""
    import h5py
    try:
        with h5py.File(path, "r") as h:
            def visit(obj):
                for k in obj.attrs:
                    obj.attrs[k]
                if isinstance(obj, h5py.Dataset):
                    obj[()]
            visit(h)
            h.visititems(lambda name, obj: visit(obj))
    except Exception as e:  # noqa: BLE001 (h5py raises OSError, RuntimeError, ValueError, KeyError, ...)
        conn.send(_first_line(e))
        return
    conn.send(None)


READ_TIMEOUT_S = float(os.environ.get("RBC_READ_TIMEOUT_S", "60"))  # the tests shorten it


def _child_main(target, args, conn, mem_bytes):
    import resource
    if mem_bytes:  # a size read from a corrupted file must fail (MemoryError), not exhaust the machine
        try:
            with open("/proc/self/statm") as f:
                mapped = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            resource.setrlimit(resource.RLIMIT_AS, (mapped + mem_bytes, resource.RLIM_INFINITY))
        except (OSError, ValueError):
            pass
    target(*args, conn)


def child_call(target, *args, path=None):
    """target(*args, conn) in a forked child, with a time limit (READ_TIMEOUT_S plus 1 s per 20 MB
    of `path`) and an address-space limit (2 GB plus 50 times the file's size beyond what is mapped
    at the fork); (what it sent, whether it sent anything, its exit code or 'timeout'). A library
    that crashes, loops or allocates without end on a corrupted file costs the child, not the report."""
    import multiprocessing
    size = os.path.getsize(path) if path and os.path.exists(path) else 0
    ctx = multiprocessing.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child_main, args=(target, args, send, 2 * 2**30 + 50 * size))
    child.start()
    send.close()
    result, sent, code = None, False, None
    if receive.poll(READ_TIMEOUT_S + size / 20e6):
        try:
            result, sent = receive.recv(), True
        except EOFError:
            pass
    else:
        child.kill()
        code = "timeout"
    child.join()
    receive.close()
    return result, sent, code if code is not None else child.exitcode


def h5_problem(path):
    """None when every attribute and dataset of the HDF5 file reads (in a forked child: libhdf5 may
    crash on a corrupted file), else what went wrong (one line)."""
    error, sent, code = child_call(_h5_walk, path, path=path)
    if code == "timeout":
        limit = READ_TIMEOUT_S + os.path.getsize(path) / 20e6
        return f"the HDF5 library did not finish reading it in {limit:.0f} s: corrupted?"
    if not sent:
        return f"the HDF5 library died reading it, exit {code}: corrupted?"
    return error


class h5_file:
    """`with h5_file(path, who) as h:` an HDF5 file opened for reading; a missing file, one that is
    not HDF5, is truncated or corrupted, or a read error inside the block exits naming the file.
    The whole file is read once in a forked child first: a file on which libhdf5 crashes or h5py
    raises (RuntimeError, ValueError, ... on corrupted metadata) is refused before it is opened here."""

    def __init__(self, path, who):
        self.path, self.who = path, who

    def __enter__(self):
        import h5py
        if not os.path.exists(self.path):
            raise SystemExit(f"{self.who}: {self.path}: missing")
        if not os.path.isfile(self.path):
            raise SystemExit(f"{self.who}: {self.path}: not a file")
        error = h5_problem(self.path)
        if error is not None:
            raise SystemExit(f"{self.who}: {self.path}: not a readable HDF5 file (truncated, corrupted or of another "
                             f"format?): {error}")
        try:
            self.h = h5py.File(self.path, "r")
        except Exception as e:  # noqa: BLE001 (as in _h5_walk)
            raise SystemExit(f"{self.who}: {self.path}: not a readable HDF5 file (truncated, or of another format?): "
                             f"{_first_line(e)}")
        return self.h

    def __exit__(self, kind, value, tb):
        try:
            self.h.close()
        except Exception:  # noqa: BLE001 (closing a file being read; the error below names it)
            pass
        if kind is not None and issubclass(kind, (OSError, RuntimeError, ValueError, KeyError, TypeError)):
            raise SystemExit(f"{self.who}: {self.path}: cannot read ({_first_line(value)})")
        return False


def h5_dataset(h, name, path, who, length=None, finite=True):
    """Dataset `name` of an open file as a 1-D float array: present, numeric, every value finite
    (unless finite=False), `length` values when given (columns of one table)."""
    import h5py
    import numpy as np
    obj = h.get(name)
    if not isinstance(obj, h5py.Dataset):
        raise SystemExit(f"{who}: {path}: no dataset {name}" + (" (a group of that name)" if obj is not None else ""))
    if obj.dtype.kind not in "fiu" or obj.ndim != 1:
        raise SystemExit(f"{who}: {path}: dataset {name}: expected a 1-D array of numbers, got {obj.dtype} "
                         f"{obj.shape}")
    try:
        a = np.asarray(obj[()], dtype=float)
    except (OSError, RuntimeError, ValueError) as e:
        raise SystemExit(f"{who}: {path}: dataset {name}: cannot read ({str(e).splitlines()[0]})")
    if length is not None and a.size != length:
        raise SystemExit(f"{who}: {path}: dataset {name}: {a.size} values, expected {length} (as the other columns "
                         "of its table)")
    if finite and not np.isfinite(a).all():
        k = int(np.flatnonzero(~np.isfinite(a))[0])
        raise SystemExit(f"{who}: {path}: dataset {name}: value {k} is {a[k]}, expected finite numbers")
    return a


def h5_number(obj, name, path, who, where=""):
    """A finite numeric attribute `name` of a file, group or dataset (`where`: its name)."""
    import numpy as np
    at = f"attribute {where + '/' if where else ''}{name}"
    if name not in obj.attrs:
        raise SystemExit(f"{who}: {path}: no {at}")
    v = obj.attrs[name]
    try:
        arr = np.asarray(v)
        ok = arr.size == 1 and arr.dtype.kind in "fiu"
        x = float(arr.reshape(-1)[0]) if ok else math.nan
    except (TypeError, ValueError):
        ok, x = False, math.nan
    if not ok or not math.isfinite(x):
        raise SystemExit(f"{who}: {path}: {at}: expected a finite number, got {v!r}")
    return x


def h5_text(obj, name, path, who, default=None):
    """A string attribute (flowsolver writes fixed-length strings: bytes in h5py)."""
    if name not in obj.attrs:
        if default is not None:
            return default
        raise SystemExit(f"{who}: {path}: no attribute {name}")
    v = obj.attrs[name]
    if isinstance(v, bytes):
        try:
            return v.decode()
        except UnicodeDecodeError:
            raise SystemExit(f"{who}: {path}: attribute {name}: not UTF-8 text")
    if not isinstance(v, str):
        raise SystemExit(f"{who}: {path}: attribute {name}: expected text, got {v!r}")
    return v


# ---------------------------------------------------------------------------------------------
# VTK surfaces


def _read_surface(path, field, conn):
    """In a child process (surface): VTK's XML reader on path; sends (points, triangles, values)
    or a message. VTK can abort the process on a corrupted file (std::bad_alloc on a block size
    read from it): that kills the child, not the report."""
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkCommand, vtkLogger, vtkObject
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    # VTK's own error lines (several, coloured) stay off stderr: the refusal is the one line
    vtkObject.GlobalWarningDisplayOff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    errors = []
    r = vtkXMLPolyDataReader()
    r.AddObserver(vtkCommand.ErrorEvent, lambda obj, ev: errors.append(ev))
    r.SetFileName(path)
    r.Update()
    pd = r.GetOutput()
    if errors or r.GetErrorCode() != 0 or pd is None or pd.GetPoints() is None:
        conn.send("not a readable VTK surface (VTK's XML reader failed on it)")
        return
    pts = vtk_to_numpy(pd.GetPoints().GetData()).astype(float)
    polys = pd.GetPolys()
    conn_ids = vtk_to_numpy(polys.GetConnectivityArray()) if polys is not None else np.zeros(0, dtype=int)
    values = None
    if field is not None:
        a = pd.GetPointData().GetArray(field)
        if a is None:
            conn.send(f"no point field {field}")
            return
        values = vtk_to_numpy(a).astype(float)
    conn.send((pts, np.asarray(conn_ids, dtype=np.int64), values))


def surface(path, who, field=None):
    """(points N x 3, triangles M x 3, point field or None) of a .vtp (VTK's own reader, in a
    child process: a file that makes VTK abort is refused like any other bad file)."""
    if not os.path.exists(path):
        raise SystemExit(f"{who}: {path}: missing")
    result, sent, code = child_call(_read_surface, path, field, path=path)
    if not sent:
        raise SystemExit(f"{who}: {path}: not a readable VTK surface (VTK's reader "
                         + ("did not finish" if code == "timeout" else f"died on it, exit {code}") + ")")
    if isinstance(result, str):
        raise SystemExit(f"{who}: {path}: {result}")
    pts, conn, values = result
    if conn.size % 3:
        raise SystemExit(f"{who}: {path}: polygons that are not triangles")
    tris = conn.reshape(-1, 3)
    if pts.ndim != 2 or pts.shape[1] != 3 or not np_isfinite_all(pts):
        raise SystemExit(f"{who}: {path}: points that are not finite 3-D coordinates")
    if tris.size and (tris.min() < 0 or tris.max() >= len(pts)):
        raise SystemExit(f"{who}: {path}: triangles naming points beyond the {len(pts)} points")
    if values is not None and values.shape[0] != len(pts):
        raise SystemExit(f"{who}: {path}: point field {field}: {values.shape[0]} values for {len(pts)} points")
    return pts, tris, values


def np_isfinite_all(a):
    import numpy as np
    return bool(np.isfinite(a).all())


def section(pts, tris, z):
    """Segments [(x0, y0, x1, y1)] where the triangles cross the plane z = const (a side view's outline)."""
    import numpy as np
    out = []
    dz = pts[:, 2] - z
    for t in tris:
        s = dz[t]
        crossings = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (s[a] < 0) != (s[b] < 0):
                w = s[a] / (s[a] - s[b])
                p = pts[t[a]] + w * (pts[t[b]] - pts[t[a]])
                crossings.append(p[:2])
        if len(crossings) == 2:
            out.append((*crossings[0], *crossings[1]))
    return np.array(out).reshape(-1, 4)


# ---------------------------------------------------------------------------------------------
# writing


def csv_text(rows):
    s = io.StringIO()
    csv.writer(s).writerows(rows)  # the csv module's \r\n, as the reports have always been written
    return s.getvalue()


def _tmp(path):
    root, ext = os.path.splitext(path)
    return f"{root}.tmp-{os.getpid()}{ext}"


class Outputs:
    """A report's files, all or none: `with Outputs(who) as out: out.text(path, s); out.figure(path, fig)`
    writes each to a temporary in its directory and renames them all at the end of the block; an
    exception in the block (a refusal) removes the temporaries. A write that fails is a
    WriteError (exit 4) naming the file and the OS error."""

    def __init__(self, who):
        self.who, self.pending = who, []
        _LIVE.add(self)

    def __enter__(self):
        return self

    def _write(self, path, write):
        tmp = _tmp(path)
        self.pending.append((tmp, path))
        try:
            write(tmp)
        except OSError as e:
            raise WriteError(f"{self.who}: {path}: cannot write ({e.strerror or e})")

    def text(self, path, text):
        def write(tmp):
            with open(tmp, "w") as f:
                f.write(text)
        self._write(path, write)

    def figure(self, path, fig, dpi=110):
        kind = os.path.splitext(path)[1][1:].lower() or "png"
        if kind not in fig.canvas.get_supported_filetypes():
            raise SystemExit(f"{self.who}: {path}: not a figure format matplotlib writes (.{kind}); expected .png, "
                             ".pdf or .svg")
        self._write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=kind))

    def __exit__(self, kind, value, tb):
        if kind is None:
            try:
                for tmp, path in self.pending:
                    os.replace(tmp, path)
                self.pending = []
            except OSError as e:
                self._clean()
                raise WriteError(f"{self.who}: {path}: cannot write ({e.strerror or e})")
        self._clean()
        return False

    def _clean(self):
        for tmp, _ in self.pending:
            try:
                os.remove(tmp)
            except OSError:
                pass
        self.pending = []
        _LIVE.discard(self)


_LIVE = set()  # Outputs whose files are not renamed yet (cli removes their temporaries on a refusal)


def write_atomic(path, text, who="report"):
    with Outputs(who) as out:
        out.text(path, text)


def save_figure(fig, path, dpi=110, who="report"):
    with Outputs(who) as out:
        out.figure(path, fig, dpi)
