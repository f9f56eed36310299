#!/usr/bin/python3
"""Whole-process speed of `granjump sweep` at 10^6 samples, several binaries and the NumPy baseline
alternated in one run (so a loaded machine inflates them alike), with CPU time (user + sys of the
child) beside wall time, and the load average before and after.

  /usr/bin/python3 tests/bench/sweep_speed.py [--reps K] [--threads T] [--spec FILE] GRANJUMP [GRANJUMP_OLD ...]

Each repetition runs, for every binary, `sweep --spec examples/sweep-catching-dam.toml --samples
1000000` with the spec's method (qmc) and with `--method mc`, then `tests/bench/sweep_numpy_baseline.py
1000000` (plain Monte Carlo, the same chain and statistics). Prints medians and the ratios NumPy /
granjump (mc against mc) by CPU and by wall time, and old / new when two binaries are given.
"""
import argparse
import os
import resource
import statistics
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPEC = os.path.join(ROOT, "examples", "sweep-catching-dam.toml")
NUMPY = os.path.join(ROOT, "tests", "bench", "sweep_numpy_baseline.py")


def run(cmd):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--threads", type=int, default=0, help="--threads for granjump (0: all cores)")
    ap.add_argument("--spec", default=SPEC, help="spec file (default examples/sweep-catching-dam.toml); give one with "
                    "coefficients = \"dem\" to time an older binary whose default set differs")
    a = ap.parse_args()
    load0 = os.getloadavg()
    rows = {}
    for _ in range(a.reps):
        for b in a.binaries:
            for m in ("qmc", "mc"):
                cmd = [b, "sweep", "--spec", a.spec, "--samples", "1000000"]
                if m == "mc":
                    cmd += ["--method", "mc"]
                if a.threads:
                    cmd += ["--threads", str(a.threads)]
                rows.setdefault((b, m), []).append(run(cmd))
        rows.setdefault(("numpy", "mc"), []).append(run(["/usr/bin/python3", NUMPY, "1000000", "1"]))
    load1 = os.getloadavg()
    med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v)) for k, v in rows.items()}
    print(f"load average before {load0[0]:.2f}, after {load1[0]:.2f}; {a.reps} repetitions, medians; "
          f"granjump threads: {a.threads or 'all cores'}")
    print("| run (10^6 samples, examples/sweep-catching-dam.toml) | wall, whole process [s] | CPU user+sys [s] |")
    print("| --- | --- | --- |")
    for (b, m), (w, c) in med.items():
        print(f"| {b} {m} | {w:.3f} | {c:.3f} |")
    nw, nc = med[("numpy", "mc")]
    for b in a.binaries:
        w, c = med[(b, "mc")]
        print(f"NumPy / {b} (mc): CPU {nc / c:.2f}x, wall {nw / w:.2f}x")
    if len(a.binaries) > 1:
        new = a.binaries[0]
        for old in a.binaries[1:]:
            for m in ("qmc", "mc"):
                (wn, cn), (wo, co) = med[(new, m)], med[(old, m)]
                print(f"{old} / {new} ({m}): CPU {co / cn:.2f}x, wall {wo / wn:.2f}x")


if __name__ == "__main__":
    main()
