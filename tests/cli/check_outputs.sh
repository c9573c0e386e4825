# Shared by the reliability tests (sourced): check_files DIR succeeds when every file in DIR is
# complete: HDF5 opens (and has its version attribute), VTK XML ends with </VTKFile>, every
# .pvd entry names a file that exists, text ends with a newline, no temporary is left (with a
# second argument "allow-tmp": temporaries are allowed, as right after a kill -9).
check_files() {
  /usr/bin/python3 - "$1" "${2:-}" <<'PY'
import glob, os, re, sys
import h5py
bad = []
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*"))):
    name = os.path.basename(f)
    if os.path.isdir(f):
        continue
    if ".tmp-" in name:
        if sys.argv[2] != "allow-tmp":
            bad.append(f"{name}: temporary left behind")
    elif name.endswith(".h5"):
        try:
            with h5py.File(f, "r") as h:
                h.attrs["version"]
        except Exception as e:
            bad.append(f"{name}: {e}")
    elif name.endswith((".vtu", ".vtp", ".pvd")):
        text = open(f, "rb").read()
        if not text.rstrip().endswith(b"</VTKFile>"):
            bad.append(f"{name}: truncated")
        if name.endswith(".pvd"):
            for ref in re.findall(rb'file="([^"]+)"', text):
                if not os.path.exists(os.path.join(os.path.dirname(f), ref.decode())):
                    bad.append(f"{name}: lists {ref.decode()}, which does not exist")
    elif not open(f, "rb").read().endswith(b"\n"):
        bad.append(f"{name}: truncated")
for b in bad:
    print("  bad file:", b)
sys.exit(1 if bad else 0)
PY
}
