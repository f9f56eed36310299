#!/usr/bin/env bash
# The complete 2-D standing-jump case at H/d = 10 (examples/scenes/jump-2d-h10.toml, paper fidelity unless
# FIDELITY is set): fill, bore, control, steady state, 10 snapshots. Prints the report, the wall time and
# the CPU time (the CPU time is the honest figure on a shared, loaded machine).
#   tests/bench/dem_jump_case.sh [THREADS]    (GRANJUMP=..., FIDELITY=quick|medium|paper)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
gj=${GRANJUMP:-$root/build/app/granjump}
threads=${1:-2}
[[ -x $gj ]] || { echo "$0: no granjump at $gj (build it, or set GRANJUMP)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
TIMEFORMAT='time: wall %R s, user %U s, sys %S s'
time "$gj" simulate --scene "$root/examples/scenes/jump-2d-h10.toml" --fidelity "${FIDELITY:-paper}" \
  --threads "$threads" --snapshots "$out/snapshots" --flux-csv "$out/flux.csv" --no-progress
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
ls "$out/snapshots" | wc -l | xargs echo "files in the snapshot directory:"
