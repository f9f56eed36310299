#!/usr/bin/env bash
# lammps_collision.sh PEERS_COMPARE WORKDIR: binary collisions in LAMMPS with the exported contact law; their
# restitution must be granjump's (the clamped law's, dem::clamped_restitution) within 0.3 %.
set -euo pipefail
compare=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
command -v lmp >/dev/null || { echo "FAIL: 'lmp' not found: install Debian lammps (./quickstart does)"; exit 1; }
mkdir -p "$work"
ein=$("$compare" --tsuji-input 0.5)
(cd "$work" && lmp -in "$here/binary_collision.lmp" -var ein "$ein" -log none >collision.out 2>&1) \
  || { echo "FAIL: LAMMPS exited with $?"; tail -20 "$work/collision.out"; exit 1; }
"$compare" --collision "$work/collision.out" 0.5 0.003
