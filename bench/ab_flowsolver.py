#!/usr/bin/python3
"""Time two flowsolver binaries on a developed flow, interleaved (A, B, A, B, ...).

    ab_flowsolver.py --a OLD_BIN --b NEW_BIN --checkpoint CK.h5 [--checkpoint-b CK_B.h5]
                     [--span-us 4] [--threads 2] [--reps 3] [--work DIR]

Each run resumes the same checkpoint (a state some way into a real run, so that the timing
includes the list rebuilds, sampling and cell diagnostics of a developed flow, not the seeded
lattice that bench_flow starts from) and advances it by --span-us simulated microseconds,
with run.threads = --threads and its outputs under --work. From each run's closing "done:" line:
steps, wall seconds (the run loop; set-up and checkpoint reading excluded), particle-steps per
second; per binary the medians, and B / A of the wall seconds per simulated microsecond. Then
whether the two binaries' final states are identical, bit for bit (every dataset of the
final checkpoints), which is what a change meant to be exact (a faster list build, a
reordered loop with the same arithmetic) must show. With --checkpoint-b, B resumes that
checkpoint instead (a run of the same scene with another setting, e.g. sph.viscosity_substeps,
which a resume cannot change; A and B may be the same binary): the timing is compared, the final
states are not.

How the issue-#12 levers are A/B-tested: build the previous main in a git worktree
(`git worktree add /tmp/prev main~1 && cmake -S /tmp/prev -B /tmp/prev/build ...`), then
`bench/ab_flowsolver.py --a /tmp/prev/build/flowsolver/flowsolver --b build/flowsolver/flowsolver
--checkpoint RUN/checkpoint.h5`.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

import h5py
import numpy as np

WHO = "ab_flowsolver"
DONE = re.compile(r"done: (\d+) steps, t = ([\d.eE+-]+) ms, ([\d.]+) s wall, ([\d.]+) M particle-steps/s")


def run_once(binary, ck, t_end_ms, threads, out):
    cmd = [binary, "--resume", ck, "--set", "run.stop_when=end_time", "--set", f"run.end_time={t_end_ms!r}",
           "--set", f"run.output_dir={out}", "--set", f"run.threads={threads}"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    m = DONE.findall(p.stdout)
    if p.returncode != 0 or not m:
        tail = "\n".join(p.stdout.splitlines()[-5:])
        sys.exit(f"{WHO}: {binary} exited {p.returncode} without a 'done:' line:\n{tail}")
    steps, t, wall, rate = m[-1]
    return {"steps": int(steps), "t_ms": float(t), "wall": float(wall), "rate": float(rate)}


def identical(ck_a, ck_b):
    """(same?, the first differing dataset or None)."""
    with h5py.File(ck_a, "r") as a, h5py.File(ck_b, "r") as b:
        names = []
        a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
        for n in names:
            if n not in b or not np.array_equal(a[n][()], b[n][()]):
                return False, n
    return True, None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--a", required=True, help="binary A (the previous main)")
    ap.add_argument("--b", required=True, help="binary B (the change)")
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--checkpoint-b", default=None, help="B resumes this checkpoint instead (another setting's run)")
    ap.add_argument("--span-us", type=float, default=4.0, help="simulated microseconds per run (default 4)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--work", default="ab_work")
    a = ap.parse_args()
    for b in (a.a, a.b):
        if not os.access(b, os.X_OK):
            sys.exit(f"{WHO}: {b}: not an executable")
    cks = {"A": a.checkpoint, "B": a.checkpoint_b or a.checkpoint}
    t_end_ms = {}
    for tag, ck in cks.items():
        try:
            with h5py.File(ck, "r") as f:
                t0 = float(f.attrs["time_us"])
        except (OSError, KeyError) as e:
            sys.exit(f"{WHO}: {ck}: not a flowsolver checkpoint ({e})")
        if tag == "A":
            t0_us = t0
        t_end_ms[tag] = (t0 + a.span_us) / 1000.0
    os.makedirs(a.work, exist_ok=True)
    res = {"A": [], "B": []}
    for rep in range(a.reps):
        for tag, binary in (("A", a.a), ("B", a.b)):
            r = run_once(binary, cks[tag], t_end_ms[tag], a.threads, os.path.join(a.work, tag))
            r["s_per_us"] = r["wall"] / a.span_us
            res[tag].append(r)
            print(f"{WHO}: rep {rep + 1} {tag}: {r['steps']} steps, {r['wall']:.2f} s wall, "
                  f"{r['s_per_us']:.3f} s/us, {r['rate']:.3f} M particle-steps/s", flush=True)
    med = {k: statistics.median(x["s_per_us"] for x in v) for k, v in res.items()}
    rate = {k: statistics.median(x["rate"] for x in v) for k, v in res.items()}
    print(f"{WHO}: checkpoint {a.checkpoint} (t = {t0_us / 1000:.5f} ms) + {a.span_us} us, {a.threads} threads, "
          f"{a.reps} interleaved pairs")
    print(f"{WHO}: A {a.a}: median {med['A']:.3f} s/us, {rate['A']:.3f} M particle-steps/s")
    print(f"{WHO}: B {a.b}: median {med['B']:.3f} s/us, {rate['B']:.3f} M particle-steps/s")
    if med["A"] > 0:
        pairs = [b["s_per_us"] / x["s_per_us"] for x, b in zip(res["A"], res["B"]) if x["s_per_us"] > 0]
        print(f"{WHO}: B / A wall per simulated us: {med['B'] / med['A']:.3f} "
              f"(median of the pairs' ratios {statistics.median(pairs):.3f})")
    else:
        print(f"{WHO}: B / A wall per simulated us: not resolved (A's runs took under 0.01 s; raise --span-us)")
    if cks["A"] != cks["B"]:
        print(f"{WHO}: B resumed {cks['B']}: final states not compared")
        return
    same, first = identical(os.path.join(a.work, "A", "checkpoint.h5"), os.path.join(a.work, "B", "checkpoint.h5"))
    print(f"{WHO}: final states " + ("identical, bit for bit" if same else f"differ (first: {first})"))


if __name__ == "__main__":
    main()
