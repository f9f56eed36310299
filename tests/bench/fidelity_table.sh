#!/usr/bin/env bash
# Run time against error of the DEM fidelity levels (issue 6, item 5; manuals/validation.md).
# For each validation case given, runs the standing jump at each level with SEEDS initial-lattice seeds
# (init.seed = 1..SEEDS: the realisation scatter of L, which no level can beat), measures each run with
# the pipeline of `granjump validate`, and prints per level the mean and sd of L over the seeds, the
# difference of the mean from `paper`'s, the seed-1 L, and the mean wall and CPU time of a simulation
# (CPU is the honest cost on a shared machine) with its ratio to `paper`'s.
#   tests/bench/fidelity_table.sh [--threads T] [--seeds N] [--levels "quick medium paper"] CASE...
#   (GRANJUMP=path/to/granjump; cases are names of data/validation/index.toml; `paper` must be a level)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
gj=${GRANJUMP:-$root/build/app/granjump}
threads=1
seeds=3
levels="quick medium paper"
cases=()
while (($#)); do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --levels) levels=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) cases+=("$1"); shift ;;
  esac
done
((${#cases[@]})) || { echo "$0: give at least one case name" >&2; exit 2; }
[[ " $levels " == *" paper "* ]] || { echo "$0: --levels must include paper (the reference)" >&2; exit 2; }
[[ -x $gj ]] || { echo "$0: no granjump at $gj (build it, or set GRANJUMP)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run_one() {  # scene level tag -> prints "L wall cpu" (L = nan if no steady jump / no jump measured)
  local scene=$1 level=$2 dir=$out/$3
  mkdir -p "$dir"
  /usr/bin/time -f "%e %U %S" -o "$dir/time" "$gj" simulate --scene "$scene" --fidelity "$level" --threads "$threads" \
    --snapshots "$dir/snapshots" --flux-csv "$dir/flux.csv" --no-progress --format json > "$dir/simulate.json" 2> "$dir/err" || true
  local L
  L=$("$gj" measure --snapshots "$dir/snapshots" --format json 2>/dev/null |
      /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["jump"]["length_m"])' 2>/dev/null) || L=nan
  read -r wall user sys < "$dir/time"
  echo "$L $wall $(awk -v u="$user" -v s="$sys" 'BEGIN{print u+s}')"
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $("$gj" --version 2>/dev/null || echo 'granjump ?'); threads $threads; seeds 1..$seeds"
printf '| case | level | mean L [m] | sd of L [m] | mean / mean_paper - 1 | L, seed 1 [m] | wall [s] | CPU [s] | CPU / CPU_paper |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
for c in "${cases[@]}"; do
  scene=$root/data/validation/scenes/$c.toml
  [[ -f $scene ]] || { echo "$0: no scene $scene" >&2; exit 2; }
  : > "$out/$c.runs"
  for ((k = 1; k <= seeds; ++k)); do
    sed "s/^seed = .*/seed = $k/" "$scene" > "$out/$c-seed$k.toml"
    for lv in $levels; do
      echo "$lv $k $(run_one "$out/$c-seed$k.toml" "$lv" "$c-$lv-$k")" >> "$out/$c.runs"
    done
  done
  /usr/bin/python3 - "$c" "$levels" "$out/$c.runs" <<'PY'
import math, statistics as st, sys
case, levels, path = sys.argv[1], sys.argv[2].split(), sys.argv[3]
runs = {}
for line in open(path):
    lv, k, L, wall, cpu = line.split()
    runs.setdefault(lv, []).append((int(k), float(L), float(wall), float(cpu)))
def summary(lv):
    r = runs[lv]
    Ls = [x[1] for x in r if math.isfinite(x[1])]
    return (st.mean(Ls) if Ls else math.nan, st.stdev(Ls) if len(Ls) > 1 else math.nan, len(Ls), len(r),
            next((x[1] for x in r if x[0] == 1), math.nan), st.mean(x[2] for x in r), st.mean(x[3] for x in r))
ref = summary("paper")
for lv in levels:
    m, sd, n, total, L1, wall, cpu = summary(lv)
    note = "" if n == total else f" ({total - n} of {total} runs without a jump)"
    print(f"| {case} | {lv}{note} | {m:.3f} | {sd:.3f} | {100 * (m / ref[0] - 1):+.1f} % | {L1:.3f} | {wall:.1f} | {cpu:.1f} | {cpu / ref[6]:.3f} |")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
