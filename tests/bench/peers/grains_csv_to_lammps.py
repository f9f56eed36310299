#!/usr/bin/python3
"""Convert a granjump grain CSV (header id,r,x,z,vx,vz,wy in 2-D or id,r,x,y,z,vx,vy,vz,wx,wy,wz in 3-D,
SI units, chute frame: x down the slope, z normal to the base, base at z = 0) into a LAMMPS data file for
atom_style sphere (units si).

Axes: LAMMPS 2-D runs in its x-y plane, so in 2-D LAMMPS (x, y) = chute (x, z) and, to keep the frame
right-handed, LAMMPS omega_z = -(chute omega_y). In 3-D the axes are the chute's. LAMMPS atom IDs start
at 1: LAMMPS id = granjump id + 1 (as `granjump export`).

usage: grains_csv_to_lammps.py GRAINS.csv OUT.data --length-m L [--width-m W] [--rho-kg-m3 2500]
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("out")
    ap.add_argument("--length-m", type=float, required=True, help="period along x [m]")
    ap.add_argument("--width-m", type=float, default=0.0, help="period along y [m] (3-D)")
    ap.add_argument("--rho-kg-m3", type=float, default=2500.0)
    a = ap.parse_args()
    with open(a.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{a.csv}: no grains")
    three_d = "y" in rows[0]
    if three_d and a.width_m <= 0:
        sys.exit(f"{a.csv}: a 3-D grain file needs --width-m > 0")
    top = max(float(r["z"]) + float(r["r"]) for r in rows)
    out = [f"granjump grains from {a.csv.split('/')[-1]} ({'3-D' if three_d else '2-D'}, SI)", "",
           f"{len(rows)} atoms", "1 atom types", "",
           f"0 {a.length_m!r} xlo xhi"]
    if three_d:
        out += [f"0 {a.width_m!r} ylo yhi", f"0 {2 * top!r} zlo zhi"]
    else:
        out += [f"0 {2 * top!r} ylo yhi", "-0.5 0.5 zlo zhi"]
    out += ["", "Atoms # sphere", ""]
    # atom-ID atom-type diameter density x y z
    for r in rows:
        d = 2 * float(r["r"])
        x = float(r["x"]) % a.length_m
        if three_d:
            out.append(f"{int(r['id']) + 1} 1 {d!r} {a.rho_kg_m3!r} {x!r} {float(r['y']) % a.width_m!r} {r['z']}")
        else:
            out.append(f"{int(r['id']) + 1} 1 {d!r} {a.rho_kg_m3!r} {x!r} {r['z']} 0")
    out += ["", "Velocities", ""]
    # atom-ID vx vy vz wx wy wz
    for r in rows:
        if three_d:
            out.append(f"{int(r['id']) + 1} {r['vx']} {r['vy']} {r['vz']} {r['wx']} {r['wy']} {r['wz']}")
        else:
            out.append(f"{int(r['id']) + 1} {r['vx']} {r['vz']} 0 0 0 {-float(r['wy'])!r}")
    with open(a.out + ".tmp", "w") as f:
        f.write("\n".join(out) + "\n")
    import os
    os.replace(a.out + ".tmp", a.out)


if __name__ == "__main__":
    main()
