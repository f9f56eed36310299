#!/usr/bin/env bash
# export_batch.sh GRANJUMP INDEX WORKDIR: `granjump export --cases INDEX` writes one deck directory per case of
# the index (in.lammps, grains.data, measure.sh), and run_all.sh / slurm-array.sh, executable, that visit every
# case: run_all.sh is run with stand-in commands (MPIRUN=true, GRANJUMP=true) and must leave a measure.json in
# every case directory. No LAMMPS needed.
set -euo pipefail
gj=$1 index=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
"$gj" export --cases "$index" --engine lammps --gate-opening-over-H 0.8 --run-time 1 --out "$work"
n_index=$(grep -c '^\[\[case\]\]' "$index")
n_dirs=$(find "$work" -mindepth 1 -maxdepth 1 -type d | wc -l)
[[ $n_dirs -eq $n_index ]] || fail "$n_dirs case directories for $n_index cases in $index"
for dir in "$work"/*/; do
  for f in in.lammps grains.data measure.sh; do [[ -s "$dir$f" ]] || fail "no $dir$f"; done
  [[ -x "$dir/measure.sh" ]] || fail "$dir/measure.sh is not executable"
  grep -q "OUTLET GATE: FIXED opening" "$dir/in.lammps" || fail "$dir/in.lammps names no outlet gate"
done
for s in run_all.sh slurm-array.sh; do [[ -x "$work/$s" ]] || fail "$s is not executable"; done
sh -n "$work/run_all.sh" || fail "run_all.sh: shell syntax"
bash -n "$work/slurm-array.sh" || fail "slurm-array.sh: shell syntax"
grep -q "^#SBATCH --array=0-$((n_index - 1))\$" "$work/slurm-array.sh" || fail "slurm-array.sh: not one task per case"
grep -qF 'MPIRUN:-mpirun} -np "${NP:-2}" ${LMP:-lmp} -in in.lammps' "$work/run_all.sh" || fail "run_all.sh: no mpirun line"
MPIRUN=true GRANJUMP=true "$work/run_all.sh" >"$work/run_all.out"
n_json=$(find "$work" -name measure.json | wc -l)
[[ $n_json -eq $n_index ]] || fail "run_all.sh measured $n_json of $n_index cases"
echo "ok: $n_index cases, one deck directory each, run_all.sh visited all of them"
