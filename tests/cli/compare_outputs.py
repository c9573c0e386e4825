#!/usr/bin/python3
"""Two flowsolver run directories hold the same outputs: the same files, and in each every
dataset and attribute (HDF5), every line (VTK XML, CSV, text), provenance aside: the version, the
resolved scene (whose run.* keys tell how each run was stopped) and the run's own bookkeeping
(the next checkpoint's time, the lock and temporaries). Prints each difference; exit 1 if any.
Usage: compare_outputs.py DIR_A DIR_B"""
import os
import sys

import h5py
import numpy as np

SKIP_FILES = {"run.lock", "scene.toml"}          # scene.toml: the resolved scene (provenance)
SKIP_ATTRS = {"version", "scene", "next_checkpoint_us"}
VTK_PROVENANCE = {"version", "config", "scene"}  # field data of every VTK file


def h5_items(path):
    out = {}
    with h5py.File(path, "r") as h:
        def visit(name, obj):
            for k, v in obj.attrs.items():
                if k not in SKIP_ATTRS:
                    out[f"{name}@{k}"] = np.asarray(v).tobytes() if not isinstance(v, (str, bytes)) else v
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
        for k, v in h.attrs.items():
            if k not in SKIP_ATTRS:
                out[f"@{k}"] = np.asarray(v).tobytes() if not isinstance(v, (str, bytes)) else v
        h.visititems(visit)
    return out


def vtk_items(path):
    """A VTK XML file's points, cells and arrays (field data less provenance) as bytes: its
    appended, compressed data shifts with the provenance strings' lengths, so bytes would not do."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkXMLGenericDataObjectReader()
    r.SetFileName(path)
    r.Update()
    d = r.GetOutput()
    out = {"points": vtk_to_numpy(d.GetPoints().GetData()).tobytes() if d.GetPoints() else b""}
    if d.IsA("vtkPolyData") and d.GetPolys():
        out["polys"] = vtk_to_numpy(d.GetPolys().GetData()).tobytes()
    for where, data in (("point", d.GetPointData()), ("cell", d.GetCellData()), ("field", d.GetFieldData())):
        for i in range(data.GetNumberOfArrays()):
            arr = data.GetAbstractArray(i)
            name = arr.GetName()
            if where == "field" and name in VTK_PROVENANCE:
                continue
            if arr.IsA("vtkDataArray"):
                out[f"{where}:{name}"] = vtk_to_numpy(arr).tobytes()
            else:
                out[f"{where}:{name}"] = "\n".join(arr.GetValue(k) for k in range(arr.GetNumberOfValues()))
    return out


def text_lines(path):
    # comment lines of CSV / text files carry the version
    return [l for l in open(path, "rb").read().split(b"\n") if not l.startswith(b"#")]


def main(a, b):
    files = lambda d: sorted(f for f in os.listdir(d) if f not in SKIP_FILES and ".tmp-" not in f and
                             not f.endswith(".log") and os.path.isfile(os.path.join(d, f)))
    fa, fb = files(a), files(b)
    bad = []
    if fa != fb:
        bad.append(f"file lists differ: only in {a}: {sorted(set(fa) - set(fb))}, only in {b}: {sorted(set(fb) - set(fa))}")
    for f in sorted(set(fa) & set(fb)):
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if f.endswith(".h5"):
            ia, ib = h5_items(pa), h5_items(pb)
            for k in sorted(set(ia) | set(ib)):
                if ia.get(k) != ib.get(k):
                    bad.append(f"{f}: {k} differs" + ("" if k in ia and k in ib else " (missing on one side)"))
        elif f.endswith((".vtu", ".vtp")):
            ia, ib = vtk_items(pa), vtk_items(pb)
            for k in sorted(set(ia) | set(ib)):
                if ia.get(k) != ib.get(k):
                    bad.append(f"{f}: {k} differs" + ("" if k in ia and k in ib else " (missing on one side)"))
        else:
            la, lb = text_lines(pa), text_lines(pb)
            if la != lb:
                n = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
                bad.append(f"{f}: line {n + 1} differs ({len(la)} against {len(lb)} lines)")
    for x in bad:
        print("  differs:", x)
    print(f"compared {len(set(fa) & set(fb))} files: {'the same' if not bad else f'{len(bad)} differences'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
