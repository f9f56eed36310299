#!/usr/bin/env bash
# lammps_equivalence.sh GRANJUMP PEERS_COMPARE SCENE WORKDIR: export SCENE to LAMMPS, run it with
# `mpirun -np 2 lmp`, run it in granjump, and compare (peers_compare: mean velocity and flow depth within 2 %).
set -euo pipefail
gj=$1 compare=$2 scene=$3 work=$4
for tool in lmp mpirun; do
  command -v "$tool" >/dev/null || { echo "FAIL: '$tool' not found: install Debian lammps and openmpi-bin (./quickstart does)"; exit 1; }
done
rm -rf "$work"
"$gj" export --scene "$scene" --engine lammps --out "$work/deck"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# --oversubscribe: CI may report fewer slots than 2; it also makes idle ranks yield the core.
(cd "$work/deck" && mpirun --oversubscribe --bind-to none -np 2 lmp -in in.lammps -log lammps.log \
  >lammps.out 2>&1) || { echo "FAIL: LAMMPS exited with $?"; tail -20 "$work/deck/lammps.out"; exit 1; }
grep -m1 -o 'LAMMPS ([^)]*)' "$work/deck/lammps.out" || true
grep -m1 -o '[0-9]* by [0-9]* by [0-9]* MPI processor grid' "$work/deck/lammps.out" || true
"$compare" "$scene" "$work/deck/lammps.out" 0.02
