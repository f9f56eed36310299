#!/usr/bin/env bash
# granjump DEM thread scaling on the benchmark scene (examples/scenes/uniform-chute-2d.toml, 2000 grains,
# 5000 settling + 20000 timed steps) with 1 and 2 threads. With two binaries (a baseline and a new one) every
# repetition runs baseline 1 thread, baseline 2 threads, new 1 thread, new 2 threads, interleaved in one run.
# Prints each run (particle-steps/s of the timed steps, wall and CPU time of the process, load average), then per
# binary the medians, the 1 -> 2 thread speed-up and the CPU-time efficiency (1-thread CPU / 2-thread CPU: 1 when
# the second thread does no extra work), and with two binaries the new/baseline ratios of the same run (1 thread,
# 2 threads, speed-up) and the invariants: 1-thread mean velocity identical in both binaries (full JSON number),
# each binary's 2-thread runs identical to each other. Load average before and after (on a shared machine a
# 2-thread figure means something only when the other core is idle).
#   tests/bench/dem_threads.sh [REPS [GRANJUMP [GRANJUMP_NEW]]]   (default REPS 5, GRANJUMP build/app/granjump)
#   SCENE=path.toml to use another periodic-chute scene.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
reps=${1:-5}
bins=("${2:-${GRANJUMP:-$root/build/app/granjump}}")
[[ $# -ge 3 ]] && bins+=("$3")
scene=${SCENE:-$root/examples/scenes/uniform-chute-2d.toml}
for b in "${bins[@]}"; do
  [[ -x $b ]] || { echo "$0: no granjump at $b (build it, or pass its path)" >&2; exit 2; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= reps; r++)); do
  for v in "${!bins[@]}"; do
    for t in 1 2; do
      /usr/bin/time -f "%e %U %S" -o "$out/b$v.t$t.$r.time" "${bins[$v]}" simulate --scene "$scene" --threads "$t" \
        --format json --no-progress >"$out/b$v.t$t.$r.json"
      cut -d' ' -f1 /proc/loadavg >"$out/b$v.t$t.$r.load"
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$out" "$reps" "${bins[@]}" <<'PY'
import json, statistics, sys
out, reps, bins = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
names = ["baseline", "new"] if len(bins) == 2 else ["granjump"]
vel, meds = {}, []
for v, name in enumerate(names):
    print(f"{name}: {bins[v]}")
    med = {}
    for t in (1, 2):
        pss, cpu, wall = [], [], []
        for r in range(1, reps + 1):
            j = json.load(open(f"{out}/b{v}.t{t}.{r}.json"))
            w, u, s = map(float, open(f"{out}/b{v}.t{t}.{r}.time").read().split()[-3:])
            p = j['performance']['particle_steps_per_second']
            pss.append(p), cpu.append(u + s), wall.append(w)
            load = open(f"{out}/b{v}.t{t}.{r}.load").read().strip()
            print(f"  threads {t} rep {r}: {p:.4g} particle-steps/s, wall {w:.2f} s, CPU {u + s:.2f} s "
                  f"(user {u:.2f}, sys {s:.2f}), mean velocity {j['flow']['mean_velocity_m_s']!r} m/s, load {load}")
            vel.setdefault((v, t), set()).add(j['flow']['mean_velocity_m_s'])
        med[t] = (statistics.median(pss), statistics.median(cpu), statistics.median(wall))
    (p1, c1, w1), (p2, c2, w2) = med[1], med[2]
    print(f"  median: 1 thread {p1:.4g}, 2 threads {p2:.4g} particle-steps/s; speed-up {p2 / p1:.3f}x "
          f"(process wall {w1:.2f} s -> {w2:.2f} s: {w1 / w2:.3f}x); CPU {c1:.2f} s -> {c2:.2f} s, "
          f"efficiency {c1 / c2:.3f}")
    meds.append(med)
for v, name in enumerate(names):
    print(f"{name}: 2-thread runs {'identical' if len(vel[(v, 2)]) == 1 else 'DIFFER'} ({len(vel[(v, 2)])} distinct "
          f"mean velocities), 1-thread runs {'identical' if len(vel[(v, 1)]) == 1 else 'DIFFER'}")
if len(names) == 2:
    (b1, _, _), (b2, _, _) = meds[0][1], meds[0][2]
    (n1, _, _), (n2, _, _) = meds[1][1], meds[1][2]
    same = vel[(0, 1)] == vel[(1, 1)] and len(vel[(0, 1)]) == 1
    print(f"new / baseline (same run): 1 thread {n1 / b1:.3f}x, 2 threads {n2 / b2:.3f}x; speed-up {b2 / b1:.3f}x -> "
          f"{n2 / n1:.3f}x; new 2 threads / baseline 1 thread {n2 / b1:.3f}x")
    print(f"1-thread mean velocity, baseline vs new: {'identical' if same else 'DIFFERENT'} "
          f"({sorted(vel[(0, 1)])} vs {sorted(vel[(1, 1)])})")
PY
