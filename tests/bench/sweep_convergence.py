#!/usr/bin/python3
"""Run time against error of `granjump sweep` (mc, lhs, qmc) and the NumPy baseline.

  /usr/bin/python3 tests/bench/sweep_convergence.py BUILD_DIR [OUT_DIR]

1. Speed: alternates `granjump sweep --spec examples/sweep-catching-dam.toml --samples 1000000` (mc and
   qmc, all cores) with tests/bench/sweep_numpy_baseline.py (mc, 10^6), 5 times; prints the medians of
   wall time (whole process) and CPU time, and the ratios.
2. Convergence: for N = 10^3 .. 10^7 and each method, R seeds; error = RMS over seeds of (estimate -
   reference) for the 95 % quantile of the required dam height and for P(required height > 11 m). The
   reference is the mean of 10 qmc runs of 10^7 samples (10^8 samples in all) with its own standard error.
Writes OUT_DIR/sweep-convergence.md (table) and OUT_DIR/sweep-convergence.png (gnuplot).
"""
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPEC = os.path.join(ROOT, "examples", "sweep-catching-dam.toml")
NUMPY = os.path.join(ROOT, "tests", "bench", "sweep_numpy_baseline.py")
DAM = 11.0


def run(cmd):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return out, wall, cpu


def granjump(gj, method, n, seed, fmt="json"):
    out, wall, cpu = run([gj, "sweep", "--spec", SPEC, "--method", method, "--samples", str(n), "--seed", str(seed),
                          "--dam-height", str(DAM), "--format", fmt])
    j = json.loads(out)
    q95 = [q["value"] for q in j["outputs"]["required_height_m"]["quantiles"] if abs(q["p"] - 0.95) < 1e-12][0]
    return q95, j["overflow"]["p"], wall, cpu


def speed(gj, reps=5):
    rows = {"granjump mc": [], "granjump qmc": [], "numpy mc": []}
    for _ in range(reps):
        for m in ("mc", "qmc"):
            _, _, wall, cpu = granjump(gj, m, 1000000, 1)
            rows["granjump " + m].append((wall, cpu))
        out, wall, cpu = run(["/usr/bin/python3", NUMPY, "1000000", "1"])
        rows["numpy mc"].append((wall, cpu, json.loads(out)["seconds"]))
    med = {k: (statistics.median(r[0] for r in v), statistics.median(r[1] for r in v)) for k, v in rows.items()}
    inner = statistics.median(r[2] for r in rows["numpy mc"])
    return med, inner


def main():
    build = sys.argv[1]
    out_dir = sys.argv[2] if len(sys.argv) > 2 else "."
    os.makedirs(out_dir, exist_ok=True)
    gj = os.path.join(build, "app", "granjump")
    lines = []
    med, inner = speed(gj)
    lines.append("| run (10^6 samples, examples/sweep-catching-dam.toml) | wall, whole process [s] | CPU [s] |")
    lines.append("| --- | --- | --- |")
    for k, (w, c) in med.items():
        lines.append(f"| {k} | {w:.3f} | {c:.3f} |")
    lines.append(f"| numpy mc, inside the script (no start-up, no import) | {inner:.3f} | |")
    g, nmp = med["granjump mc"], med["numpy mc"]
    lines.append("")
    lines.append(f"NumPy / granjump (mc): wall {nmp[0] / g[0]:.1f}x (whole processes), "
                 f"{inner / g[0]:.1f}x (NumPy's own timer), CPU {nmp[1] / g[1]:.1f}x.")
    lines.append("")
    print("\n".join(lines), flush=True)

    ref_q, ref_p = [], []
    for seed in range(1001, 1011):
        q, p, _, _ = granjump(gj, "qmc", 10000000, seed)
        ref_q.append(q), ref_p.append(p)
    rq, rp = statistics.mean(ref_q), statistics.mean(ref_p)
    sq, sp = statistics.stdev(ref_q) / math.sqrt(10), statistics.stdev(ref_p) / math.sqrt(10)
    lines.append(f"Reference (10 x 10^7 qmc = 10^8 samples): q95 = {rq:.5f} m (standard error {sq:.1e} m), "
                 f"P(H_req > {DAM:g} m) = {rp:.6f} (standard error {sp:.1e}).")
    lines.append("")
    lines.append("| N | method | median wall [s] | RMS error q95 [m] | RMS error P(>11 m) | seeds |")
    lines.append("| --- | --- | --- | --- | --- | --- |")
    data = []
    for n, reps in ((1000, 40), (10000, 20), (100000, 10), (1000000, 5), (10000000, 2)):
        for m in ("mc", "lhs", "qmc"):
            res = [granjump(gj, m, n, seed) for seed in range(1, reps + 1)]
            eq = math.sqrt(statistics.mean((r[0] - rq) ** 2 for r in res))
            ep = math.sqrt(statistics.mean((r[1] - rp) ** 2 for r in res))
            wall = statistics.median(r[2] for r in res)
            lines.append(f"| {n:.0e} | {m} | {wall:.3f} | {eq:.2e} | {ep:.2e} | {reps} |")
            data.append((n, m, wall, eq, ep))
            print(lines[-1], flush=True)
    with open(os.path.join(out_dir, "sweep-convergence.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    dat = os.path.join(out_dir, "sweep-convergence.dat")
    with open(dat, "w") as f:
        for m in ("mc", "lhs", "qmc"):
            f.write(f"# {m}: N wall error_q95 error_p\n")
            for n, mm, wall, eq, ep in data:
                if mm == m:
                    f.write(f"{n} {wall} {eq} {ep}\n")
            f.write("\n\n")
    png = os.path.join(out_dir, "sweep-convergence.png")
    gp = f"""set terminal pngcairo noenhanced size 1000,450 font 'Sans,10'
set output '{png}'
set multiplot layout 1,2
set logscale xy
set grid
set xlabel 'samples N'
set ylabel 'RMS error of q95 [m]'
set title 'q95 of the required dam height'
plot '{dat}' index 0 using 1:3 w lp lw 2 title 'mc', '' index 1 using 1:3 w lp lw 2 title 'lhs', \
     '' index 2 using 1:3 w lp lw 2 title 'qmc', 2*{data[0][3]:.4g}*sqrt(1000/x) dt 2 lc 'grey' title 'N^-1/2'
set ylabel 'RMS error of P(required height > 11 m)'
set title 'overflow probability of an 11 m dam'
plot '{dat}' index 0 using 1:4 w lp lw 2 title 'mc', '' index 1 using 1:4 w lp lw 2 title 'lhs', \
     '' index 2 using 1:4 w lp lw 2 title 'qmc'
unset multiplot
"""
    subprocess.run(["gnuplot"], input=gp, text=True, check=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
