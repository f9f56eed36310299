#!/usr/bin/env bash
# lammps_standing_jump.sh GRANJUMP PEERS_COMPARE SCENE WORKDIR: run the standing-jump SCENE in granjump (it records
# its outlet-gate opening in a flux CSV), export it to LAMMPS replaying that schedule, run the deck with
# `mpirun -np 2 lmp`, then check it (peers_compare --standing-jump) and measure its snapshot dumps.
set -euo pipefail
gj=$(readlink -f "$1") compare=$2 scene=$3 work=$4
for tool in lmp mpirun; do
  command -v "$tool" >/dev/null || { echo "FAIL: '$tool' not found: install Debian lammps and openmpi-bin (./quickstart does)"; exit 1; }
done
rm -rf "$work"
mkdir -p "$work"
# the small scene forms no steady jump: simulate ends with exit 3 (no steady state) but writes its flux CSV
rc=0
"$gj" simulate --scene "$scene" --threads 1 --no-progress --flux-csv "$work/flux.csv" >"$work/granjump.txt" 2>&1 || rc=$?
if [[ $rc -ne 0 && $rc -ne 3 ]]; then echo "FAIL: granjump simulate exited with $rc"; cat "$work/granjump.txt"; exit 1; fi
grep -m1 '^verdict' "$work/granjump.txt" || true
"$gj" export --scene "$scene" --engine lammps --gate-schedule "$work/flux.csv" --snapshots 3 --out "$work/deck"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
(cd "$work/deck" && mpirun --oversubscribe --bind-to none -np 2 lmp -in in.lammps -log lammps.log -screen none \
  >lammps.out 2>&1) || { echo "FAIL: LAMMPS exited with $?"; tail -20 "$work/deck/lammps.log"; exit 1; }
grep -m1 -o 'LAMMPS ([^)]*)' "$work/deck/lammps.log" || true
grep -m1 -o '[0-9]* by [0-9]* by [0-9]* MPI processor grid' "$work/deck/lammps.log" || true
"$compare" --standing-jump "$scene" "$work/deck" "$work/flux.csv"
# and the measurement command the deck names (the jump of this small scene is not steady: exit 3 is allowed)
cmd=$(grep -m1 -o "read by: .*" "$work/deck/in.lammps" | sed 's/^read by: granjump //')
rc=0
(cd "$work/deck" && eval "\"$gj\" $cmd") >"$work/measure.txt" 2>&1 || rc=$?
if [[ $rc -ne 0 && $rc -ne 3 ]]; then echo "FAIL: granjump measure exited with $rc"; cat "$work/measure.txt"; exit 1; fi
grep -m1 'snapshots of' "$work/measure.txt" || { echo "FAIL: granjump measure read no snapshots"; cat "$work/measure.txt"; exit 1; }
