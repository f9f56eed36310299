#!/usr/bin/env bash
# What two cores give this machine, against what granjump's two threads get (issue 4, thread speed-up).
# Interleaves, REPS times: one 1-thread run alone; one pinned to each CPU (taskset; the vCPUs of this machine
# need not be equally fast); two 1-thread runs at once (independent processes: the machine's ceiling for any
# 2-thread code, no synchronisation at all); one 2-thread run. Scene
# examples/scenes/uniform-chute-2d.toml (2000 grains, 5000 + 20000 steps). Prints each rate and the medians:
#   ceiling = (sum of the two concurrent 1-thread rates) / (1-thread rate alone)
#   speed-up = (2-thread rate) / (1-thread rate alone)
# With a third argument BASELINE (another granjump binary), each repetition also runs it alone and with 2 threads,
# and the baseline's speed-up of the same run is printed beside the new one.
#   tests/bench/dem_parallel_ceiling.sh [REPS] [GRANJUMP] [BASELINE]
set -euo pipefail
reps=${1:-5}
root=$(cd "$(dirname "$0")/../.." && pwd)
gj=${2:-$root/build/app/granjump}
base=${3:-}
scene=$root/examples/scenes/uniform-chute-2d.toml
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
rate() { ${pin:-} "${bin:-$gj}" simulate --scene "$scene" --threads "$1" --format json 2>/dev/null |
  /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['performance']['particle_steps_per_second'])"; }
echo "machine: $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq "$reps"); do
  a=$(rate 1)
  c0=$(pin="taskset -c 0" rate 1); c1=$(pin="taskset -c 1" rate 1)
  rate 1 > "$tmp/p" & q=$(rate 1); wait; p=$(cat "$tmp/p")
  t=$(rate 2)
  ba=0 bt=0
  if [[ -n $base ]]; then ba=$(bin=$base rate 1); bt=$(bin=$base rate 2); fi
  echo "$a $p $q $t $c0 $c1 $ba $bt $(cut -d' ' -f1 /proc/loadavg)" >> "$tmp/all"
  printf 'rep %d: alone %.3e | cpu0 %.3e cpu1 %.3e | pair %.3e + %.3e | 2 threads %.3e | baseline alone %.3e, 2 threads %.3e particle-steps/s | load %s\n' \
    "$i" "$a" "$c0" "$c1" "$p" "$q" "$t" "$ba" "$bt" "$(cut -d' ' -f1 /proc/loadavg)"
done
/usr/bin/python3 - "$tmp/all" <<'PY'
import statistics as st, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
alone = st.median(r[0] for r in rows)
pair = st.median(r[1] + r[2] for r in rows)
two = st.median(r[3] for r in rows)
print(f"median: alone {alone:.3e}, two concurrent 1-thread runs {pair:.3e} in all, 2 threads {two:.3e} particle-steps/s")
c0 = st.median(r[4] for r in rows)
c1 = st.median(r[5] for r in rows)
print(f"ceiling (two independent processes / one alone): {pair / alone:.3f}x; granjump 2 threads / 1 thread: {two / alone:.3f}x "
      f"({two / pair:.0%} of the ceiling)")
slow, fast = min(c0, c1), max(c0, c1)
print(f"pinned 1-thread: cpu0 {c0:.3e}, cpu1 {c1:.3e} (fast/slow {fast / slow:.3f}); an even static split runs at the slow "
      f"CPU's pace: bound 2 x slow = {2 * slow:.3e}, i.e. {2 * slow / fast:.3f}x of a 1-thread run on the fast CPU; "
      f"granjump 2 threads / pinned 1 thread: {two / slow:.3f}x (slow), {two / fast:.3f}x (fast)")
if rows[0][6] > 0:
    ba = st.median(r[6] for r in rows)
    bt = st.median(r[7] for r in rows)
    print(f"baseline, same run: alone {ba:.3e}, 2 threads {bt:.3e}: {bt / ba:.3f}x ({bt / pair:.0%} of the ceiling); "
          f"new / baseline: 1 thread {alone / ba:.3f}x, 2 threads {two / bt:.3f}x")
PY
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
