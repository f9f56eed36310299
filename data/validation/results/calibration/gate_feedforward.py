#!/usr/bin/env python3
"""The outlet opening a standing jump settles at, against the critical depth h F^(2/3) of its incoming flux: the
feed-forward of the inflow boundary's gate in `validate --design` (lib/src/validation/design_check.cpp).

    data/validation/results/calibration/gate_feedforward.py

Reads every 2-D case of results.csv (its incoming h and F) and cases/CASE/simulate.json (the outlet opening at
the run's end, in the steady window) and fits opening / (h F^(2/3)) = c0 + c1 ln F by least squares; prints the
fit, its rms residual and the range of the ratio."""
import csv
import json
import math
import os

here = os.path.dirname(os.path.abspath(__file__))
x, y = [], []
for r in csv.DictReader(open(os.path.join(here, "results.csv"))):
    sj = os.path.join(here, "cases", r["case"], "simulate.json")
    if r["dim"] != "2d" or not os.path.exists(sj):
        continue
    opening = json.load(open(sj))["jump"]["outlet_opening_m"]
    h, F = float(r["h_m"]), float(r["F"])
    x.append(math.log(F))
    y.append(opening / (h * F ** (2.0 / 3.0)))
n = len(x)
mx, my = sum(x) / n, sum(y) / n
c1 = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sum((a - mx) ** 2 for a in x)
c0 = my - c1 * mx
rms = math.sqrt(sum((b - c0 - c1 * a) ** 2 for a, b in zip(x, y)) / (n - 2))
print(f"{n} 2-D cases: opening / (h F^(2/3)) = {c0:.4f} {c1:+.4f} ln F (rms {rms:.4f}); ratio {min(y):.3f} to "
      f"{max(y):.3f}, F {math.exp(min(x)):.3f} to {math.exp(max(x)):.3f}")
