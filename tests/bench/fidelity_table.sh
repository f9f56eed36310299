#!/usr/bin/env bash
# Run time against error of the DEM fidelity levels (issue 6, item 5; manuals/validation.md).
# For each validation case given, runs the standing jump at each level with SEEDS initial-lattice seeds
# (init.seed = 1..SEEDS: the realisation scatter of L, which no level can beat), measures each run with
# the pipeline of `granjump validate`, and prints per level the mean and sd of L over the seeds, the
# difference of the mean from `paper`'s, the seed-1 L, and the mean wall and CPU time of a simulation
# (CPU is the honest cost on a shared machine) with its ratio to `paper`'s.
#   tests/bench/fidelity_table.sh [--threads T] [--seeds N|A-B] [--levels "quick medium paper"] [--keep DIR] CASE...
#   (GRANJUMP=path/to/granjump; cases are names of data/validation/index.toml; `paper` must be a level;
#   --seeds A-B: seeds A..B; --keep DIR: keep each run's simulate.json, measure.json, time and the per-run
#   list CASE.runs (level seed L wall CPU) in DIR instead of a deleted temporary directory)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
gj=${GRANJUMP:-$root/build/app/granjump}
threads=1
seeds=3
levels="quick medium paper"
keep=
cases=()
while (($#)); do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --levels) levels=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    -h|--help) sed -n 2,11p "$0"; exit 0 ;;
    *) cases+=("$1"); shift ;;
  esac
done
((${#cases[@]})) || { echo "$0: give at least one case name" >&2; exit 2; }
[[ " $levels " == *" paper "* ]] || { echo "$0: --levels must include paper (the reference)" >&2; exit 2; }
[[ -x $gj ]] || { echo "$0: no granjump at $gj (build it, or set GRANJUMP)" >&2; exit 2; }
if [[ $seeds =~ ^([0-9]+)-([0-9]+)$ ]]; then first=${BASH_REMATCH[1]}; last=${BASH_REMATCH[2]}
elif [[ $seeds =~ ^[0-9]+$ ]]; then first=1; last=$seeds
else echo "$0: --seeds '$seeds': expected N or A-B" >&2; exit 2; fi
((first >= 1 && last >= first)) || { echo "$0: --seeds '$seeds': expected 1 <= A <= B" >&2; exit 2; }
if [[ -n $keep ]]; then mkdir -p "$keep"; out=$(cd "$keep" && pwd)
else out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi

run_one() {  # scene level tag -> prints "L wall cpu" (L = nan if no steady jump / no jump measured)
  local scene=$1 level=$2 dir=$out/$3
  mkdir -p "$dir"
  /usr/bin/time -f "%e %U %S" -o "$dir/time" "$gj" simulate --scene "$scene" --fidelity "$level" --threads "$threads" \
    --snapshots "$dir/snapshots" --flux-csv "$dir/flux.csv" --no-progress --format json > "$dir/simulate.json" 2> "$dir/err" || true
  local L
  "$gj" measure --snapshots "$dir/snapshots" --format json > "$dir/measure.json" 2>/dev/null || true
  L=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["jump"]["length_m"])' "$dir/measure.json" 2>/dev/null) || L=nan
  [[ -n $keep ]] && rm -rf "$dir/snapshots"
  read -r wall user sys < "$dir/time"
  echo "$L $wall $(awk -v u="$user" -v s="$sys" 'BEGIN{print u+s}')"
}

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); $("$gj" --version 2>/dev/null || echo 'granjump ?'); threads $threads; seeds $first..$last"
printf '| case | level | mean L [m] | sd of L [m] | mean / mean_paper - 1 | 95 %% interval (Welch) | L, seed 1 [m] | wall [s] | CPU [s] | CPU / CPU_paper |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n'
for c in "${cases[@]}"; do
  scene=$root/data/validation/scenes/$c.toml
  [[ -f $scene ]] || { echo "$0: no scene $scene" >&2; exit 2; }
  : > "$out/$c.runs"
  for ((k = first; k <= last; ++k)); do
    sed "s/^seed = .*/seed = $k/" "$scene" > "$out/$c-seed$k.toml"
    for lv in $levels; do
      echo "$lv $k $(run_one "$out/$c-seed$k.toml" "$lv" "$c-$lv-$k")" >> "$out/$c.runs"
    done
  done
  /usr/bin/python3 - "$c" "$levels" "$out/$c.runs" <<'PY'
import math, statistics as st, sys
from scipy import stats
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
def interval(a, b):  # 95 % Welch interval of mean_a / mean_b - 1 (b's mean taken as exact in the ratio)
    if a[2] < 2 or b[2] < 2: return "n/a"
    va, vb = a[1] ** 2 / a[2], b[1] ** 2 / b[2]
    if va + vb == 0: return "n/a"
    dof = (va + vb) ** 2 / (va ** 2 / (a[2] - 1) + vb ** 2 / (b[2] - 1))
    h = stats.t.ppf(0.975, dof) * math.sqrt(va + vb)
    return f"{100 * (a[0] - h - b[0]) / b[0]:+.1f} to {100 * (a[0] + h - b[0]) / b[0]:+.1f} %"
ref = summary("paper")
for lv in levels:
    s = summary(lv)
    m, sd, n, total, L1, wall, cpu = s
    note = "" if n == total else f" ({total - n} of {total} runs without a jump)"
    ci = "" if lv == "paper" else interval(s, ref)
    print(f"| {case} | {lv}{note} | {m:.3f} | {sd:.3f} | {100 * (m / ref[0] - 1):+.1f} % | {ci} | {L1:.3f} | {wall:.1f} | {cpu:.1f} | {cpu / ref[6]:.3f} |")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
