#!/usr/bin/python3
"""Writes a synthetic 2-D standing jump in granjump's snapshot format (snapshots.toml + CSVs).

Known answer: a prescribed depth-averaged velocity u(x) with its maximum (the jump start) at
x_s = 1.5 m and the end of the deceleration (the jump end) at x_e = 2.7 m, so L = 1.2 m; constant
mass flux q = phi h u; a Bagnold-with-slip velocity profile u(z) = u_s + A [1 - (1 - z/h)^1.5] with
u_s = 0.8 u; grains of mean diameter d = 4 cm (+-15 %), one per 5 cm cell at a random place inside
it (no overlaps), plus 5 % velocity fluctuations. Not a DEM result: a field to try the measurement on.

The same grains are also written as gzipped LAMMPS `dump custom` files of a 2-D run (LAMMPS x along
the chute, y normal to the base, z = 0; columns id radius x y z vx vy vz omegax omegay omegaz), to
exercise `granjump measure --lammps-dump` (timestep 3e-4 s, one dump every 1000 steps).

usage: /usr/bin/python3 make_synthetic_jump.py [OUTDIR [LAMMPS_OUTDIR]]
       (defaults: synthetic-jump-2d and synthetic-jump-2d-lammps beside this script)
Deterministic (seeded), so the committed example is reproducible byte for byte.
"""
import gzip
import os
import sys

import numpy as np

X_S, X_E, U_MAX = 1.5, 2.7, 2.5      # jump start [m], end [m], velocity at the start [m/s]
A_UP, D_DOWN, K = 1.5, 1.5, 5.0      # du/dx upstream [1/s], inside the jump [1/s], curvature at the start [1/(m s)]
H_S = 0.2                            # thickness at the start [m]
D, S, SLOPE = 0.04, 0.05, 24.0       # mean grain diameter [m], cell size [m], slope [deg]
X0, X1, IGNORE = 0.2, 4.0, 0.5       # grains from X0 to X1; the measurement ignores x < IGNORE
SNAPSHOTS, DT = 10, 0.3              # as the paper: 10 snapshots 0.3 s apart


def u_mean(x):
    xa, xb = X_S - A_UP / K, X_S + D_DOWN / K
    ramp = lambda x1: -0.5 * K * (x1 - X_S) ** 2
    if x < xa:
        return U_MAX + ramp(xa) - A_UP * (xa - x)
    if x <= xb:
        return U_MAX + ramp(x)
    ub = U_MAX + ramp(xb)
    return ub - D_DOWN * (min(x, X_E) - xb)


def thickness(x):
    return H_S * U_MAX / u_mean(x)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                              "synthetic-jump-2d")
    lmp = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                              "synthetic-jump-2d-lammps")
    os.makedirs(out, exist_ok=True)
    os.makedirs(lmp, exist_ok=True)
    rng = np.random.default_rng(2023)
    manifest = [
        "# Synthetic 2-D standing jump written by make_synthetic_jump.py (not a DEM run).",
        f"# Prescribed: jump start {X_S} m, end {X_E} m, L = {X_E - X_S:.1f} m, h = {H_S} m and u = {U_MAX} m/s at the start.",
        'format = "granjump-snapshots-1"', 'dim = "2d"', f"slope_deg = {SLOPE}", f"d_m = {D}", "rho_p = 2500.0",
        f"chute_length_m = {X1}", f"ignore_x_below_m = {IGNORE}", ""]
    for t in range(SNAPSHOTS):
        name = f"snap_{t:04d}.csv"
        lines = ["id,r,x,z,vx,vz,wy"]
        atoms = []
        gid = 0
        for i in range(int((X1 - X0) / S)):
            xc = X0 + (i + 0.5) * S
            h, phase = thickness(xc), rng.uniform()
            k = 0
            while (k + phase) * S < h:
                r = 0.5 * D * rng.uniform(0.85, 1.15)
                x = X0 + i * S + r + (S - 2 * r) * rng.uniform()
                z = k * S + r + (S - 2 * r) * rng.uniform()
                hx, ux = thickness(x), u_mean(x)
                us = 0.8 * ux                      # slip velocity; depth average of the Bagnold part is 0.6 A
                amp = (ux - us) / 0.6
                zeta = min(z / hx, 1.0)
                vx = (us + amp * (1 - (1 - zeta) ** 1.5)) * (1 + 0.05 * rng.standard_normal())
                vz = 0.05 * ux * rng.standard_normal()
                wy = vx / r * 0.1 * rng.standard_normal()
                gid += 1
                lines.append(f"{gid},{r:.5f},{x:.5f},{z:.5f},{vx:.4f},{vz:.4f},{wy:.3f}")
                # LAMMPS 2-D: y is the chute normal; rotation about chute y is about -z in LAMMPS.
                atoms.append(f"{gid} {r:.5f} {x:.5f} {z:.5f} 0 {vx:.4f} {vz:.4f} 0 0 0 {-wy:.3f}")
                k += 1
        with open(os.path.join(out, name), "w") as f:
            f.write("\n".join(lines) + "\n")
        step = 40000 + 1000 * t
        dump = ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", str(len(atoms)), "ITEM: BOX BOUNDS pp ff pp",
                f"0 {X1}", "0 2", "-0.5 0.5", "ITEM: ATOMS id radius x y z vx vy vz omegax omegay omegaz"] + atoms
        with open(os.path.join(lmp, f"dump.{step}.gz"), "wb") as raw:
            with gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as f:
                f.write(("\n".join(dump) + "\n").encode())
        manifest += ["[[snapshot]]", f'file = "{name}"', f"time_s = {12.0 + DT * t:.1f}", ""]
    with open(os.path.join(out, "snapshots.toml"), "w") as f:
        f.write("\n".join(manifest))
    print(f"wrote {SNAPSHOTS} snapshots to {out} and {lmp}")


if __name__ == "__main__":
    main()
