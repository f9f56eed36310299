#!/usr/bin/env bash
# granjump DEM throughput on the benchmark scene (examples/scenes/uniform-chute-2d.toml) with 1 and 2
# threads, alternated in one run, REPS repetitions; prints each run, then medians and the 1 -> 2 ratio.
#   tests/bench/dem_threads.sh [REPS]        (GRANJUMP=path/to/granjump to choose the binary)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
gj=${GRANJUMP:-$root/build/app/granjump}
reps=${1:-5}
scene=$root/examples/scenes/uniform-chute-2d.toml
[[ -x $gj ]] || { echo "$0: no granjump at $gj (build it, or set GRANJUMP)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= reps; r++)); do
  for t in 1 2; do
    "$gj" simulate --scene "$scene" --threads "$t" --format json --no-progress >"$out/t$t.$r.json"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$reps" <<'PY'
import json, statistics, sys
out, reps = sys.argv[1], int(sys.argv[2])
res = {t: [json.load(open(f"{out}/t{t}.{r}.json")) for r in range(1, reps + 1)] for t in (1, 2)}
for t in (1, 2):
    for r, j in enumerate(res[t], 1):
        print(f"threads {t} rep {r}: {j['performance']['particle_steps_per_second']:.4g} particle-steps/s, "
              f"wall {j['performance']['wall_s']:.3f} s, mean velocity {j['flow']['mean_velocity_m_s']:.5f} m/s")
med = {t: statistics.median(j['performance']['particle_steps_per_second'] for j in res[t]) for t in (1, 2)}
print(f"median: 1 thread {med[1]:.4g}, 2 threads {med[2]:.4g} particle-steps/s; speed-up {med[2] / med[1]:.3f}")
PY
