#!/usr/bin/python3
"""Tabulates the long-window momentum budgets that run.sh wrote (RUN/<case>.budget.json) as residuals.csv: per case
the snapshot count, every x-momentum term over the incoming momentum flux, the residual with its standard error,
and the closure's terms (k at both ends, held mass over the trapezoid). Prints the summary line the README quotes.
Usage (repository root): data/validation/results/budget-long/summary.py RUN > data/validation/results/budget-long/residuals.csv"""
import glob
import json
import math
import os
import statistics
import sys

run = sys.argv[1]
cols = ["case", "snapshots", "flux_in_N", "flux_out", "kinetic_stress", "contact_stress", "gravity", "base_shear",
        "other_walls", "storage", "residual", "residual_se", "k_in", "k_out", "holdup"]
print(",".join(cols))
res = []
for path in sorted(glob.glob(os.path.join(run, "*.budget.json"))):
    case = os.path.basename(path)[: -len(".budget.json")]
    with open(path) as f:
        b = json.load(f)["budget"]
    x, fin = b["x_momentum"], b["x_momentum"]["flux_in"]
    row = [case, b["snapshots"], "%.6g" % fin] + ["%.5f" % (x[k] / fin) for k in
                                                   ("flux_out", "kinetic_stress", "contact_stress", "gravity",
                                                    "base_shear", "other_walls", "storage", "residual",
                                                    "residual_standard_error")]
    row += ["%.4f" % b["start"]["k_hydrostatic"], "%.4f" % b["end"]["k_hydrostatic"],
            "%.4f" % (b["held_mass"] / b["held_mass_trapezoid"])]
    print(",".join(str(v) for v in row))
    res.append(abs(x["residual"] / fin))
if res:
    print("%d cases: |residual| median %.1f %%, max %.1f %%, %d within 5 %% of the incoming momentum flux"
          % (len(res), 100 * statistics.median(res), 100 * max(res), sum(r <= 0.05 for r in res)), file=sys.stderr)
