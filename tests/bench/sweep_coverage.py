#!/usr/bin/python3
"""RMS error of the 95 % quantile of the required dam height over seeds, and the coverage of its interval.

  /usr/bin/python3 tests/bench/sweep_coverage.py GRANJUMP METHOD N SEEDS REFERENCE [granjump sweep flags...]

Runs `GRANJUMP sweep --spec SPEC --method METHOD --samples N --seed S --threads 1` for S = 1..SEEDS (two at a
time, under nice), reads q95 and its interval (lo, hi) from the JSON and prints the RMS error against
REFERENCE [m], the mean half-width / 1.96 over the RMS error, and the fraction of intervals holding REFERENCE.
SPEC: environment variable SPEC, default examples/sweep-catching-dam.toml.
"""
import json
import math
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPEC = os.environ.get("SPEC", os.path.join(ROOT, "examples", "sweep-catching-dam.toml"))


def one(gj, method, n, seed, extra):
    out = subprocess.run(["nice", "-n", "10", gj, "sweep", "--spec", SPEC, "--method", method, "--samples", str(n),
                          "--seed", str(seed), "--format", "json", "--threads", "1"] + extra,
                         check=True, capture_output=True, text=True).stdout
    j = json.loads(out)
    return [q for q in j["outputs"]["required_height_m"]["quantiles"] if abs(q["p"] - 0.95) < 1e-12][0]


def main():
    gj, method, n, seeds, ref = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
    extra = sys.argv[6:]
    with ThreadPoolExecutor(2) as ex:
        qs = list(ex.map(lambda s: one(gj, method, n, s, extra), range(1, seeds + 1)))
    vals = [q["value"] for q in qs]
    rms = math.sqrt(statistics.mean((v - ref) ** 2 for v in vals))
    cover = sum(1 for q in qs if q["lo"] <= ref <= q["hi"]) / len(qs)
    hw = statistics.mean((q["hi"] - q["lo"]) / 2 for q in qs)
    print(f"{method} N={n} seeds={seeds} {' '.join(extra)}: RMS q95 error {rms:.3e} m, mean {statistics.mean(vals):.5f} m, "
          f"sd {statistics.stdev(vals):.3e} m, coverage of the 95 % interval {cover:.3f}, "
          f"half-width/1.96 over RMS {hw / 1.96 / rms:.2f}")


if __name__ == "__main__":
    main()
