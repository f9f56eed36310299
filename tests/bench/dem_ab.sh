#!/usr/bin/env bash
# A/B cost of a DEM change: two granjump binaries (before, after) run the benchmark scene
# (examples/scenes/uniform-chute-2d.toml, 2000 grains, 25000 steps) alternately on THREADS threads, REPS
# times; prints each run's CPU time (user + sys, from /usr/bin/time) and particle-steps/s, then the median
# ratio after/before of the CPU time. CPU time is the figure to quote on a loaded machine (wall time is not).
#   tests/bench/dem_ab.sh GRANJUMP_BEFORE GRANJUMP_AFTER [REPS] [THREADS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
a=$1 b=$2 reps=${3:-5} threads=${4:-1}
scene=$root/examples/scenes/uniform-chute-2d.toml
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= reps; r++)); do
  for v in a b; do
    bin=$a
    [[ $v == b ]] && bin=$b
    /usr/bin/time -f "%U %S" -o "$out/$v.$r.time" "$bin" simulate --scene "$scene" --threads "$threads" --format json \
      --no-progress >"$out/$v.$r.json"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$reps" <<'PY'
import json, statistics, sys
out, reps = sys.argv[1], int(sys.argv[2])
cpu = {v: [] for v in "ab"}
for r in range(1, reps + 1):
    for v in "ab":
        u, s = map(float, open(f"{out}/{v}.{r}.time").read().split()[-2:])
        j = json.load(open(f"{out}/{v}.{r}.json"))
        cpu[v].append(u + s)
        print(f"{'before' if v == 'a' else 'after '} rep {r}: CPU {u + s:.3f} s (user {u:.3f}, sys {s:.3f}), "
              f"{j['performance']['particle_steps_per_second']:.4g} particle-steps/s, "
              f"mean velocity {j['flow']['mean_velocity_m_s']:.9g} m/s")
ratios = [b / a for a, b in zip(cpu["a"], cpu["b"])]
print(f"median CPU: before {statistics.median(cpu['a']):.3f} s, after {statistics.median(cpu['b']):.3f} s; "
      f"after/before per repetition {', '.join(f'{x:.4f}' for x in ratios)}; median ratio {statistics.median(ratios):.4f}")
PY
