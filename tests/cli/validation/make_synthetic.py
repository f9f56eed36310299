#!/usr/bin/python3
"""Synthetic results tables for the CLI tests of `granjump calibrate` and `granjump validate --table`.

synthetic-2d.csv: 30 2-D cases drawn from the law itself with alpha = 30, beta = 1.3 (gamma = 39):
  u_s = beta u (d phi/h)^0.1 exp(N(0, 0.05)),  L/d = alpha F_s/(F - 1) exp(N(0, 0.1))   (4.2), (4.1)
so (4.3) holds with gamma = 39 and log scatter sqrt(0.05^2 + 0.1^2). Seeded: rerunning reproduces it.
subcritical-2d.csv: the same with one row at F = 0.9 (must be rejected).
Run:  /usr/bin/python3 tests/cli/validation/make_synthetic.py
"""
import math
import os
import random

here = os.path.dirname(os.path.abspath(__file__))
rng = random.Random(20230757)
g = 9.81
header = "case,dim,zeta_deg,mu_b,mu,H_over_d,d_m,h_m,u_m_s,phi,u_s_m_s,L_m,fidelity,engine,notes"


def row(i, F):
    zeta = 10 + 30 * rng.random()
    d = 0.04 if rng.random() < 0.5 else 0.02
    h = d * math.exp(math.log(3) + rng.random() * math.log(5))
    phi = 0.25 + 0.5 * rng.random()
    u = F * math.sqrt(g * h * phi * math.cos(math.radians(zeta)))
    us = 1.3 * u * (d * phi / h) ** 0.1 * math.exp(rng.gauss(0, 0.05))
    Fs = us / math.sqrt(g * d * math.cos(math.radians(zeta)))
    L = d * 30 * Fs / (F - 1) * math.exp(rng.gauss(0, 0.1)) if F > 1 else 10 * h
    mu_b = 0.05 + 0.4 * rng.random()
    return f"syn{i:02d},2d,{zeta:.6g},{mu_b:.4g},0.54,10,{d},{h:.6g},{u:.6g},{phi:.6g},{us:.6g},{L:.6g},synthetic,make_synthetic.py,"


rows = [row(i, 1.1 + 7 * rng.random() * rng.random()) for i in range(30)]
with open(os.path.join(here, "synthetic-2d.csv"), "w") as f:
    f.write("# written by tests/cli/validation/make_synthetic.py (alpha 30, beta 1.3, gamma 39)\n")
    f.write(header + "\n" + "\n".join(rows) + "\n")
with open(os.path.join(here, "subcritical-2d.csv"), "w") as f:
    f.write(header + "\n" + "\n".join(rows[:9] + [row(99, 0.9)]) + "\n")
