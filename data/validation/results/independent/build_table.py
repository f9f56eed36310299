#!/usr/bin/python3
"""The standing-jump runs of the other engines (YADE 2-D, data/validation/results/yade; LAMMPS 3-D with the
slot refill, data/validation/results/lammps-3d/slot-refill), each measured by `granjump measure`, as one
results table (the columns of manuals/validation.md), so that `granjump validate --table` judges the closures
on runs that granjump's calibration never saw.  Usage (from the repository root):
    data/validation/results/independent/build_table.py > data/validation/results/independent/results.csv"""
import glob
import json
import os
import sys
import tomllib

root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", ".."))
with open(os.path.join(root, "data", "validation", "index.toml"), "rb") as f:
    cases = {c["name"]: c for c in tomllib.load(f)["case"]}
sources = [("yade", "data/validation/results/yade/*/seed*/yade/measure.json"),
           ("lammps", "data/validation/results/lammps-3d/slot-refill/*/seed*/lammps/measure.json")]
cols = ["case", "dim", "zeta_deg", "mu_b", "mu", "H_over_d", "d_m", "h_m", "u_m_s", "phi", "u_s_m_s", "L_m",
        "h_star_m", "u_star_m_s", "phi_star", "fidelity", "engine", "notes"]
print(",".join(cols))
rows = 0
for engine, pattern in sources:
    for path in sorted(glob.glob(os.path.join(root, pattern))):
        rel = os.path.relpath(path, root)
        case_name, seed = rel.split(os.sep)[-4], rel.split(os.sep)[-3]
        c = cases[case_name]
        with open(path) as f:
            m = json.load(f)
        inc, down = m["incoming"], m["downstream"]
        row = [f"{case_name}-{engine}-{seed}", c["dim"], c["slope_deg"], c["mu_b"], c["mu"], c["H_over_d"],
               m["settings"]["d_m"], inc["h_m"], inc["u_m_s"], inc["phi"], inc["slip_velocity_m_s"],
               m["jump"]["length_m"], down["h_m"], down["u_m_s"], down["phi"], "paper" if c["dim"] == "2d" else "quick",
               engine, rel]
        print(",".join(str(v) for v in row))
        rows += 1
print(f"{rows} runs", file=sys.stderr)
