#!/usr/bin/env bash
# Engine cross-check of issue 6, item 7: the same 2-D standing-jump scene in granjump and in YADE (the
# paper's engine), for several initial-lattice seeds, both measured by the same pipeline (`granjump measure
# --format json`, default options as `granjump validate` uses them), printed as markdown tables: per seed
# each engine's h, u, phi, u_s, F, F_s, L and the relative difference, then per case the seed mean of each
# engine with its standard error, the difference of the means with its standard error and Welch's t test,
# and the mean of the per-seed (paired) differences with its standard error and paired t test. Not part of
# ctest: it takes ~5 min of CPU per case and seed.
#
#   tests/peers/yade_crosscheck.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--outlet replay|control]
#                                  [--seeds SPEC] [--resume] [--granjump-only] [--table-only] [--export DIR]
#                                  CASE...
#
# CASE: a case name of data/validation/index.toml (its scene is data/validation/scenes/CASE.toml).
# --seeds SPEC: the initial-lattice seeds (init.seed of the scene, as tests/bench/fidelity_table.sh sets
# them): N (= 1..N, default 1), A-B, or a comma list (2,4). For each seed both engines run: granjump writes
# that seed's initial grains, YADE starts from them and replays that seed's granjump outlet schedule.
# --out DIR (default yade-crosscheck/ in the current directory) receives per case and seed K:
#   CASE/seedK/scene.toml        the scene with init.seed = K
#   CASE/seedK/initial.csv       the reservoir lattice granjump starts from (`simulate --write-initial`)
#   CASE/seedK/granjump/{simulate.json,flux.csv,snapshots/,measure.json,time.txt}
#   CASE/seedK/yade/{run.json,flux.csv,snapshots/,measure.json,time.txt,yade.log}
# and table.md (the tables printed at the end, over every CASE/seed*/ found in DIR). --resume: skip a seed
# whose two measure.json exist already (with --granjump-only: whose granjump measure.json exists).
# --granjump-only: run granjump only (seeds without a YADE run count in granjump's seed mean, not in the
# paired comparison). --table-only: run nothing, print the tables of what --out holds.
# --export DIR: after the tables, write the committable copy of the run to DIR (as data/validation/results/
# yade/ holds it): table.md, per_seed.csv, summary.json and per CASE/seedK/ granjump/{measure.json,
# simulate.json,time.txt} and yade/{measure.json,run.json,time.txt}, every absolute path in a JSON string
# value cut to its file name (no snapshots, flux series or initial grains: the commands regenerate them).
# --granjump BIN defaults to $GRANJUMP, else build/app/granjump of the source tree. --fidelity defaults to
# paper (the scene files are written at paper fidelity; YADE runs the scene file's values, so only paper
# compares like with like).
# How YADE runs the scene and what differs from granjump: tests/peers/yade_standing_jump.py (header).
# The outlet gate in YADE replays granjump's recorded opening (flux.csv; --outlet control: granjump's
# controller acting on YADE's own jump instead), the snapshots start when granjump's did (its first strict
# steady sample) and are 0.3 s apart, as granjump's. The runs go one after the other (each on one core).
# Needs: yade (Debian), /usr/bin/time, /usr/bin/python3 with numpy and scipy (Debian python3-scipy).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
out=yade-crosscheck
gj=${GRANJUMP:-$root/build/app/granjump}
fidelity=paper
outlet=replay
table_only=0
resume=0
gj_only=0
seedspec=1
export_dir=
cases=()
while (($#)); do
  case $1 in
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --granjump) gj=${2:?--granjump needs a path}; shift 2 ;;
    --fidelity) fidelity=${2:?--fidelity needs a level}; shift 2 ;;
    --outlet) outlet=${2:?--outlet needs replay or control}; shift 2 ;;
    --seeds) seedspec=${2:?--seeds needs N, A-B or a comma list}; shift 2 ;;
    --resume) resume=1; shift ;;
    --granjump-only) gj_only=1; shift ;;
    --table-only) table_only=1; shift ;;
    --export) export_dir=${2:?--export needs a directory}; shift 2 ;;
    -h|--help) sed -n '2,38p' "$0"; exit 0 ;;
    -*) echo "yade_crosscheck.sh: unknown option '$1' (valid: --out, --granjump, --fidelity, --outlet, --seeds, --resume, --granjump-only, --table-only, --export)" >&2; exit 2 ;;
    *) cases+=("$1"); shift ;;
  esac
done
if ((${#cases[@]} == 0)); then
  echo "usage: tests/peers/yade_crosscheck.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--outlet replay|control] [--seeds SPEC] [--resume] [--granjump-only] [--table-only] [--export DIR] CASE..." >&2
  exit 2
fi
seeds=()
if [[ $seedspec =~ ^[0-9]+$ ]]; then
  for ((k = 1; k <= seedspec; ++k)); do seeds+=("$k"); done
elif [[ $seedspec =~ ^([0-9]+)-([0-9]+)$ ]]; then
  for ((k = BASH_REMATCH[1]; k <= BASH_REMATCH[2]; ++k)); do seeds+=("$k"); done
elif [[ $seedspec =~ ^[0-9]+(,[0-9]+)*$ ]]; then
  IFS=, read -r -a seeds <<<"$seedspec"
fi
if ((${#seeds[@]} == 0)) || [[ " ${seeds[*]} " == *" 0 "* ]]; then
  echo "yade_crosscheck.sh: --seeds '$seedspec': give N >= 1 (seeds 1..N), A-B or a comma list of seeds >= 1" >&2
  exit 2
fi
[[ -x $gj ]] || { echo "yade_crosscheck.sh: granjump binary '$gj' not found (build it or give --granjump)" >&2; exit 2; }
((gj_only || table_only)) || command -v yade >/dev/null || { echo "yade_crosscheck.sh: yade not installed (Debian: apt-get install yade)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "yade_crosscheck.sh: /usr/bin/time not found (Debian: apt-get install time)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

for c in "${cases[@]}"; do
  ((table_only)) && break
  scene0=$root/data/validation/scenes/$c.toml
  [[ -f $scene0 ]] || { echo "yade_crosscheck.sh: case '$c': no scene $scene0 (cases: data/validation/index.toml)" >&2; exit 2; }
  grep -q '^seed = ' "$scene0" || { echo "yade_crosscheck.sh: case '$c': $scene0 has no 'seed = ' line in [init]" >&2; exit 2; }
  for k in "${seeds[@]}"; do
    d=$out/$c/seed$k
    if ((resume)) && [[ -s $d/granjump/measure.json ]] && { ((gj_only)) || [[ -s $d/yade/measure.json ]]; }; then
      echo "== $c seed $k: done already (--resume)" >&2; continue
    fi
    rm -rf "$d"
    mkdir -p "$d/granjump" "$d/yade"
    sed "s/^seed = .*/seed = $k/" "$scene0" >"$d/scene.toml"
    scene=$d/scene.toml
    echo "== $c seed $k: granjump (fidelity $fidelity, 1 thread)" >&2
    "$gj" simulate --scene "$scene" --fidelity "$fidelity" --write-initial "$d/initial.csv" --steps 0 2>/dev/null
    # time.txt: wall user sys [s]
    /usr/bin/time -f "%e %U %S" -o "$d/granjump/time.txt" \
      "$gj" simulate --scene "$scene" --fidelity "$fidelity" --threads 1 --snapshots "$d/granjump/snapshots" \
      --flux-csv "$d/granjump/flux.csv" --no-progress --format json >"$d/granjump/simulate.json"
    "$gj" measure --snapshots "$d/granjump/snapshots" --format json >"$d/granjump/measure.json" \
      || echo "yade_crosscheck.sh: $c seed $k: measure of the granjump snapshots failed (exit $?)" >&2
    ((gj_only)) && continue
    echo "== $c seed $k: YADE (same initial grains, outlet: $outlet)" >&2
    /usr/bin/time -f "%e %U %S" -o "$d/yade/time.txt" \
      yade -n -x "$here/yade_standing_jump.py" "$scene" "$d/yade" --gate-schedule "$d/granjump/flux.csv" \
      --initial "$d/initial.csv" --outlet "$outlet" >"$d/yade/yade.log" 2>&1 || { echo "yade_crosscheck.sh: YADE failed, see $d/yade/yade.log" >&2; exit 1; }
    "$gj" measure --snapshots "$d/yade/snapshots" --format json >"$d/yade/measure.json" \
      || echo "yade_crosscheck.sh: $c seed $k: measure of the YADE snapshots failed (exit $?)" >&2
  done
done

PYTHONPATH=$here /usr/bin/python3 - "$out" "${cases[@]}" <<'PY' | tee "$out/table.md"
# The tables: per seed, then per case the seed means (standard errors, Welch's and the paired t test).
import csv, glob, json, math, os, re, sys
from scipy import stats
from seed_stats import load, mse, no_nan
out, cases = sys.argv[1], sys.argv[2:]
def flux_drift(p, start):   # min and max of the smoothed jump position from the first snapshot on [m]
    xs = []
    with open(p, newline="") as f:
        for r in csv.DictReader(f):
            if float(r["time_s"]) >= start - 1e-9: xs.append(float(r["jump_x_smooth_m"]))
    return (min(xs), max(xs)) if xs else (float("nan"), float("nan"))
# (column, value from measure.json, target on |YADE/granjump - 1| of the seed means from issue 6 item 7)
cols = [("h [m]", lambda m: m["incoming"]["h_m"], 0.05), ("ū [m/s]", lambda m: m["incoming"]["u_m_s"], 0.05),
        ("φ̄", lambda m: m["incoming"]["phi"], 0.05),
        ("u_s [m/s]", lambda m: m["incoming"]["slip_velocity_m_s"], 0.05),
        ("F", lambda m: m["froude"]["F"], 0.05), ("F_s", lambda m: m["froude"]["Fs"], 0.05),
        ("L [m]", lambda m: m["jump"]["length_m"], 0.10), ("x start [m]", lambda m: m["jump"]["start_m"], None),
        ("x end [m]", lambda m: m["jump"]["end_m"], None)]
ENG = ("granjump", "yade")
data = {}   # case -> seed -> engine -> values
for c in cases:
    for sd in sorted(glob.glob(os.path.join(out, c, "seed*")), key=lambda p: int(re.sub(r"\D", "", os.path.basename(p)) or 0)):
        k = int(os.path.basename(sd)[4:])
        row = {}
        for e in ENG:
            m = load(os.path.join(sd, e, "measure.json"))
            try:
                with open(os.path.join(sd, e, "time.txt")) as f:
                    w, u, s = (float(x) for x in f.read().split()[-3:])
            except (OSError, ValueError):
                m = None
            if m is None:
                break
            if e == "granjump":
                sim = load(os.path.join(sd, e, "simulate.json"))
                start = sim["times"]["strict_steady_s"] if sim and sim["times"]["strict_steady_s"] is not None else 0.0
            lo, hi = flux_drift(os.path.join(sd, e, "flux.csv"), start)
            row[e] = {"v": [f(m) for _, f, _ in cols], "drift": (lo, hi), "wall": w, "cpu": u + s}
        if "granjump" in row:  # a seed whose YADE run is missing counts in granjump's mean only
            data.setdefault(c, {})[k] = row
print("Per seed (relative differences (YADE − granjump)/granjump; incoming state at each engine's own jump "
      "start; snapshots: 10, 0.3 s apart, from granjump's first strict steady sample):")
print()
print("| case | seed | engine | " + " | ".join(c for c, _, _ in cols) + " | jump x during snapshots [m] | wall [s] | CPU user+sys [s] |")
print("|" + "---|" * (len(cols) + 6))
for c in cases:
    for k, row in sorted(data.get(c, {}).items()):
        for e in ENG:
            if e not in row:
                print("| %s | %d | %s | " % (c, k, e) + " | ".join("(not run)" for _ in cols) + " | | | |")
                continue
            r = row[e]
            print("| %s | %d | %s | " % (c, k, e) + " | ".join("%.4g" % x for x in r["v"]) +
                  " | %.2f–%.2f | %.1f | %.1f |" % (r["drift"] + (r["wall"], r["cpu"])))
        if "yade" not in row:
            continue
        g, y = row["granjump"]["v"], row["yade"]["v"]
        print("| %s | %d | YADE vs granjump | " % (c, k) + " | ".join("%+.1f %%" % (100 * (b - a) / a) if a else "n/a"
                                                             for a, b in zip(g, y)) + " | | | |")
summary = {}
for c in cases:
    rows = data.get(c, {})
    if not rows:
        continue
    seeds = sorted(rows)
    ys = [k for k in seeds if "yade" in rows[k]]   # the pairs
    n = len(ys)
    print()
    print("%s, seeds %s (granjump: %d, YADE and pairs: %d): seed means ± standard error; Δ of means = mean_YADE/mean_granjump − 1 ± "
          "its standard error (√(SE_g² + SE_Y²)/mean_granjump), p of Welch's t test; paired Δ = mean of the "
          "per-seed (YADE − granjump)/granjump ± SE, p of the paired t test; target on |Δ of means|. With one YADE "
          "run, Δ's ± is granjump's run scatter sd_g √(1 + 1/n_g) and p that of the prediction-interval t test."
          % (c, ",".join(map(str, seeds)), len(seeds), n))
    print()
    print("| quantity | granjump | YADE | Δ of means | p (Welch) | paired Δ | p (paired) | target | verdict |")
    print("|---|---|---|---|---|---|---|---|---|")
    summary[c] = {"seeds_granjump": seeds, "seeds_yade": ys}
    if n == 0:
        continue
    for j, (name, _, tgt) in enumerate(cols):
        g = [rows[k]["granjump"]["v"][j] for k in seeds]
        y = [rows[k]["yade"]["v"][j] for k in ys]
        gp = [rows[k]["granjump"]["v"][j] for k in ys]
        mg, sg = mse(g)
        my, sy = mse(y)
        rel = my / mg - 1
        rel_se = math.sqrt(sg ** 2 + sy ** 2) / abs(mg)
        if n == 1 and len(g) > 1:  # one YADE run: its deviation from granjump's mean against granjump's run scatter
            rel_se = sg * math.sqrt(len(g) + 1) / abs(mg)   # sd_g sqrt(1 + 1/n_g)
        pr = [(b - a) / a for a, b in zip(gp, y)]
        mp, sp = mse(pr)
        # p values: nan for one seed, or when the scatter is zero (the t statistic is undefined)
        if n > 1 and len(g) > 1 and rel_se > 0:
            pw = stats.ttest_ind(y, g, equal_var=False).pvalue
        elif n == 1 and len(g) > 1 and rel_se > 0:  # prediction-interval t test, n_g - 1 degrees of freedom
            pw = 2 * stats.t.sf(abs(rel) / rel_se, len(g) - 1)
        else:
            pw = float("nan")
        pp = stats.ttest_rel(y, gp).pvalue if n > 1 and sp > 0 else float("nan")
        if tgt is None:
            verdict, tg = "", ""
        else:
            tg = "±%d %%" % round(100 * tgt)
            verdict = ("meets" if abs(rel) <= tgt else "misses") + (
                "" if math.isnan(pw) else ", Δ significant (p < 0.05)" if pw < 0.05 else ", Δ not significant")
        print("| %s | %.4g ± %.2g | %.4g ± %.2g | %+.1f ± %.1f %% | %.2f | %+.1f ± %.1f %% | %.2f | %s | %s |"
              % (name, mg, sg, my, sy, 100 * rel, 100 * rel_se, pw, 100 * mp, 100 * sp, pp, tg, verdict))
        summary[c][name] = {"granjump": g, "yade": y, "mean_granjump": mg, "se_granjump": sg, "mean_yade": my,
                            "se_yade": sy, "rel_diff_of_means": rel, "rel_diff_se": rel_se, "p_welch": pw,
                            "paired_rel_diff_mean": mp, "paired_rel_diff_se": sp, "p_paired": pp, "target": tgt}
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(no_nan(summary), f, indent=1, allow_nan=False)
    f.write("\n")
with open(os.path.join(out, "per_seed.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["case", "seed", "engine", "h_m", "u_m_s", "phi", "u_s_m_s", "F", "Fs", "L_m", "x_start_m",
                "x_end_m", "jump_x_min_m", "jump_x_max_m", "wall_s", "cpu_s"])
    for c in cases:
        for k, row in sorted(data.get(c, {}).items()):
            for e in (x for x in ENG if x in row):
                r = row[e]
                w.writerow([c, k, e] + ["%.6g" % x for x in r["v"]] + ["%.4f" % x for x in r["drift"]] +
                           ["%.1f" % r["wall"], "%.1f" % r["cpu"]])
PY

[[ -n $export_dir ]] || exit 0
PYTHONPATH=$here /usr/bin/python3 - "$out" "$export_dir" "${cases[@]}" <<'PY'
# The committable copy: the tables and per-seed outputs, absolute paths cut to file names.
import glob, json, os, re, shutil, sys
from seed_stats import copy_relative as copy
out, dest, cases = sys.argv[1], sys.argv[2], sys.argv[3:]
FILES = {"granjump": ("measure.json", "simulate.json", "time.txt"), "yade": ("measure.json", "run.json", "time.txt")}
n = 0
for name in ("table.md", "per_seed.csv", "summary.json"):
    copy(os.path.join(out, name), os.path.join(dest, name))
for c in cases:
    for sd in glob.glob(os.path.join(out, c, "seed*")):
        if not re.fullmatch(r"seed\d+", os.path.basename(sd)): continue
        for eng, names in FILES.items():
            for name in names:
                src = os.path.join(sd, eng, name)
                if os.path.isfile(src):
                    copy(src, os.path.join(dest, c, os.path.basename(sd), eng, name)); n += 1
print("yade_crosscheck.sh: exported the tables and %d per-seed files to %s" % (n, dest), file=sys.stderr)
PY
