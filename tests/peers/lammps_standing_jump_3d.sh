#!/usr/bin/env bash
# Engine cross-check of issue 20, item 3: one 3-D standing-jump case of data/validation/index.toml in granjump and
# in LAMMPS, for several initial-lattice seeds, both measured by the same `granjump measure --format json`
# (default options; the LAMMPS snapshots with the reader options the exported deck names). The 3-D counterpart of
# tests/peers/lammps_standing_jump.sh (the small 2-D scene, a ctest check of the deck) done the way
# tests/peers/yade_crosscheck.sh does the 2-D comparison with YADE. Not part of ctest: at `quick` fidelity a seed
# costs ~5 min of granjump and ~30-60 min of LAMMPS on one core.
#
#   tests/peers/lammps_standing_jump_3d.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--ranks N]
#                                          [--seeds SPEC] [--resume] [--table-only] [--export DIR] CASE...
#
# CASE: a 3-D case name of data/validation/index.toml (its scene is data/validation/scenes/CASE.toml).
# --seeds SPEC: the initial-lattice seeds (init.seed of the scene): N (= 1..N, default 1), A-B or a comma list.
# For each seed K granjump runs the scene with init.seed = K (1 thread) and records its outlet-gate opening in
# its flux CSV; `granjump export --engine lammps --gate-schedule` then writes that seed's initial grains (the
# same lattice: the export builds it from the same scene and seed) and replays that opening in LAMMPS, with the
# snapshot dumps at granjump's snapshot times (from its first strict steady sample, snapshot_interval_s apart).
# --out DIR (default lammps-3d-crosscheck/ in the current directory) receives per case and seed K:
#   CASE/seedK/scene.toml        the scene with init.seed = K
#   CASE/seedK/granjump/{simulate.json,flux.csv,snapshots/,measure.json,time.txt}
#   CASE/seedK/lammps/{deck/,measure.json,time.txt,measure_command.txt}   (deck/: in.lammps, grains.data,
#                                lammps.log, flux.lammps.txt, snap.*.txt)
# and table.md (the tables printed at the end, over every CASE/seed*/ found in DIR). --resume: skip a seed whose
# two measure.json exist already, and granjump's run of a seed whose granjump measure.json exists.
# --table-only: run nothing, print the tables of what --out holds. --export DIR: after the tables, write the
# committable copy (table.md, per_seed.csv, summary.json and per CASE/seedK/ granjump/{measure.json,
# simulate.json,time.txt} and lammps/{measure.json,time.txt,measure_command.txt,lammps_log_excerpt.txt}: the
# log's version, MPI grid and GRANJUMP_PEER result lines), every absolute path in a JSON string value cut to
# its file name (no snapshots, decks, logs or flux series: the commands regenerate them).
# --granjump BIN defaults to $GRANJUMP, else build/app/granjump of the source tree. --fidelity defaults to quick
# (the validation index's level for 3-D; both engines run at the same level). --ranks: MPI ranks of LAMMPS
# (default 1). Both engines run at nice 10, one after the other. time.txt: wall, user, sys [s] of /usr/bin/time.
# Besides the measurement, the tables give each engine's grain flux over the snapshot window (grains leaving the
# reservoir and beyond the outlet per second, from flux.csv and flux.lammps.txt) and the grains held in the
# reservoir (snapshot mean), the boundary condition the measured incoming state follows from.
# Needs: lmp and mpirun (Debian lammps, openmpi-bin), /usr/bin/time, /usr/bin/python3 with scipy (Debian
# python3-scipy; the statistics are tests/peers/seed_stats.py, shared with yade_crosscheck.sh).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
out=lammps-3d-crosscheck
gj=${GRANJUMP:-$root/build/app/granjump}
fidelity=quick
ranks=1
table_only=0
resume=0
seedspec=1
export_dir=
cases=()
while (($#)); do
  case $1 in
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --granjump) gj=${2:?--granjump needs a path}; shift 2 ;;
    --fidelity) fidelity=${2:?--fidelity needs a level}; shift 2 ;;
    --ranks) ranks=${2:?--ranks needs a number}; shift 2 ;;
    --seeds) seedspec=${2:?--seeds needs N, A-B or a comma list}; shift 2 ;;
    --resume) resume=1; shift ;;
    --table-only) table_only=1; shift ;;
    --export) export_dir=${2:?--export needs a directory}; shift 2 ;;
    -h|--help) sed -n '2,36p' "$0"; exit 0 ;;
    -*) echo "lammps_standing_jump_3d.sh: unknown option '$1' (valid: --out, --granjump, --fidelity, --ranks, --seeds, --resume, --table-only, --export)" >&2; exit 2 ;;
    *) cases+=("$1"); shift ;;
  esac
done
if ((${#cases[@]} == 0)); then
  echo "usage: tests/peers/lammps_standing_jump_3d.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--ranks N] [--seeds SPEC] [--resume] [--table-only] [--export DIR] CASE..." >&2
  exit 2
fi
case $fidelity in paper|medium|quick) ;; *) echo "lammps_standing_jump_3d.sh: --fidelity '$fidelity': valid levels are paper, medium, quick" >&2; exit 2 ;; esac
[[ $ranks =~ ^[1-9][0-9]*$ && $ranks -le 64 ]] || { echo "lammps_standing_jump_3d.sh: --ranks '$ranks': give 1 to 64" >&2; exit 2; }
seeds=()
if [[ $seedspec =~ ^[0-9]+$ ]]; then
  for ((k = 1; k <= seedspec; ++k)); do seeds+=("$k"); done
elif [[ $seedspec =~ ^([0-9]+)-([0-9]+)$ ]]; then
  for ((k = BASH_REMATCH[1]; k <= BASH_REMATCH[2]; ++k)); do seeds+=("$k"); done
elif [[ $seedspec =~ ^[0-9]+(,[0-9]+)*$ ]]; then
  IFS=, read -r -a seeds <<<"$seedspec"
fi
if ((${#seeds[@]} == 0)) || [[ " ${seeds[*]} " == *" 0 "* ]]; then
  echo "lammps_standing_jump_3d.sh: --seeds '$seedspec': give N >= 1 (seeds 1..N), A-B or a comma list of seeds >= 1" >&2
  exit 2
fi
[[ -x $gj ]] || { echo "lammps_standing_jump_3d.sh: granjump binary '$gj' not found (build it or give --granjump)" >&2; exit 2; }
if ((!table_only)); then
  for tool in lmp mpirun; do
    command -v "$tool" >/dev/null || { echo "lammps_standing_jump_3d.sh: '$tool' not found (Debian: apt-get install lammps openmpi-bin)" >&2; exit 2; }
  done
fi
[[ -x /usr/bin/time ]] || { echo "lammps_standing_jump_3d.sh: /usr/bin/time not found (Debian: apt-get install time)" >&2; exit 2; }
for c in "${cases[@]}"; do   # every case checked before anything is written
  scene0=$root/data/validation/scenes/$c.toml
  [[ -f $scene0 ]] || { echo "lammps_standing_jump_3d.sh: case '$c': no scene $scene0 (cases: data/validation/index.toml)" >&2; exit 2; }
  grep -q '^dim = "3d"' "$scene0" || { echo "lammps_standing_jump_3d.sh: case '$c' is not 3-D (2-D cases: tests/peers/yade_crosscheck.sh)" >&2; exit 2; }
  grep -q '^seed = ' "$scene0" || { echo "lammps_standing_jump_3d.sh: case '$c': $scene0 has no 'seed = ' line in [init]" >&2; exit 2; }
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
gj=$(readlink -f "$gj")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

for c in "${cases[@]}"; do
  ((table_only)) && break
  scene0=$root/data/validation/scenes/$c.toml
  for k in "${seeds[@]}"; do
    d=$out/$c/seed$k
    if ((resume)) && [[ -s $d/granjump/measure.json && -s $d/lammps/measure.json ]]; then
      echo "== $c seed $k: done already (--resume)" >&2; continue
    fi
    mkdir -p "$d"
    if ! ((resume)) || ! [[ -s $d/granjump/measure.json ]]; then
      rm -rf "$d/granjump"
      mkdir -p "$d/granjump"
      sed "s/^seed = .*/seed = $k/" "$scene0" >"$d/scene.toml"
      echo "== $c seed $k: granjump (fidelity $fidelity, 1 thread)" >&2
      rc=0
      (cd "$d" && /usr/bin/time -f "%e %U %S" -o granjump/time.txt nice -n 10 "$gj" simulate --scene scene.toml \
        --fidelity "$fidelity" --threads 1 --snapshots granjump/snapshots --flux-csv granjump/flux.csv --no-progress \
        --format json >granjump/simulate.json) || rc=$?
      # exit 3: no steady state within max_time_s; the snapshots and flux CSV are still written and measured
      ((rc == 0 || rc == 3)) || { echo "lammps_standing_jump_3d.sh: $c seed $k: granjump simulate exited with $rc" >&2; exit 1; }
      "$gj" measure --snapshots "$d/granjump/snapshots" --format json >"$d/granjump/measure.json" \
        || echo "lammps_standing_jump_3d.sh: $c seed $k: measure of the granjump snapshots failed (exit $?)" >&2
    fi
    rm -rf "$d/lammps"
    mkdir -p "$d/lammps"
    echo "== $c seed $k: LAMMPS (same initial grains, granjump's outlet schedule, $ranks rank(s))" >&2
    (cd "$d" && "$gj" export --scene scene.toml --fidelity "$fidelity" --engine lammps \
      --gate-schedule granjump/flux.csv --out lammps/deck) >"$d/lammps/export.txt"
    (cd "$d/lammps/deck" && /usr/bin/time -f "%e %U %S" -o ../time.txt nice -n 10 mpirun --oversubscribe --bind-to none \
      -np "$ranks" lmp -in in.lammps -log lammps.log -screen none >lammps.out 2>&1) \
      || { echo "lammps_standing_jump_3d.sh: $c seed $k: LAMMPS failed, see $d/lammps/deck/lammps.log" >&2; exit 1; }
    # the measurement command the deck names (its reader options: dimension, timestep, slope, d, regions, width)
    cmd=$(grep -m1 -o "read by: granjump .*" "$d/lammps/deck/in.lammps" | sed 's/^read by: granjump //')
    echo "granjump $cmd --format json" >"$d/lammps/measure_command.txt"
    (cd "$d/lammps/deck" && eval "\"$gj\" $cmd --format json") >"$d/lammps/measure.json" \
      || echo "lammps_standing_jump_3d.sh: $c seed $k: measure of the LAMMPS snapshots failed (exit $?)" >&2
  done
done

PYTHONPATH=$here /usr/bin/python3 - "$out" "${cases[@]}" <<'PY' | tee "$out/table.md"
# The tables: per seed, then per case the seed means (standard errors, Welch's 95 % interval and t test).
import csv, glob, json, math, os, re, sys
out, cases = sys.argv[1], sys.argv[2:]
from seed_stats import load, mse, no_nan, welch
def rows(p, sep):   # the rows of a CSV (granjump's flux.csv) or whitespace table with a '#' header (LAMMPS's)
    with open(p, newline="") as f:
        lines = [l for l in f if l.strip()]
    if sep == ",":
        return list(csv.DictReader(lines))
    head = [l for l in lines if l.startswith("#")][-1].lstrip("#").split()
    return [dict(zip(head, l.split())) for l in lines if not l.startswith("#")]
def gj_flux(p, t0, t1):   # grains per second out of the reservoir and beyond the outlet over [t0, t1] (granjump)
    r = [x for x in rows(p, ",") if t0 - 1e-9 <= float(x["time_s"]) <= t1 + 1e-9]
    dt = float(r[-1]["time_s"]) - float(r[0]["time_s"])
    q1 = sum(float(x["q1_grains"]) for x in r[1:]); q2 = sum(float(x["q2_grains"]) for x in r[1:])
    return q1 / dt, q2 / dt
def lmp_flux(p, t0, t1):  # the same from LAMMPS's cumulative inserted and removed counts
    r = [x for x in rows(p, " ") if t0 - 1e-9 <= float(x["time_s"]) <= t1 + 1e-9]
    dt = float(r[-1]["time_s"]) - float(r[0]["time_s"])
    return ((float(r[-1]["inserted_total"]) - float(r[0]["inserted_total"])) / dt,
            (float(r[-1]["removed_total"]) - float(r[0]["removed_total"])) / dt)
def reservoir_grains(files, x_gate):   # mean number of grains upstream of the reservoir gate in the snapshots
    counts = []
    for f in files:
        with open(f) as fh:
            lines = fh.read().split("\n")
        if f.endswith(".csv"):   # granjump: a header line id,r,x,...
            ix = lines[0].split(",").index("x")
            counts.append(sum(1 for l in lines[1:] if l.strip() and float(l.split(",")[ix]) < x_gate))
        else:                    # LAMMPS dump custom: "ITEM: ATOMS id radius x ..."
            k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
            ix = lines[k].split()[2:].index("x")
            counts.append(sum(1 for l in lines[k + 1:] if l.strip() and float(l.split()[ix]) < x_gate))
    return sum(counts) / len(counts) if counts else float("nan")
# (column, value from measure.json, target on |LAMMPS/granjump - 1| of the seed means from issue 20 item 3)
cols = [("h [m]", lambda m: m["incoming"]["h_m"], 0.05), ("ū [m/s]", lambda m: m["incoming"]["u_m_s"], 0.05),
        ("φ̄", lambda m: m["incoming"]["phi"], 0.05), ("F", lambda m: m["froude"]["F"], 0.05),
        ("L [m]", lambda m: m["jump"]["length_m"], 0.10), ("h2 [m]", lambda m: m["downstream"]["h_m"], None),
        ("u_s [m/s]", lambda m: m["incoming"]["slip_velocity_m_s"], None),
        ("x start [m]", lambda m: m["jump"]["start_m"], None), ("x end [m]", lambda m: m["jump"]["end_m"], None),
        ("q_in [grains/s]", None, None), ("q_out [grains/s]", None, None), ("reservoir grains", None, None)]
ENG = ("granjump", "lammps")
data = {}   # case -> seed -> engine -> values
for c in cases:
    for sd in sorted(glob.glob(os.path.join(out, c, "seed*")), key=lambda p: int(re.sub(r"\D", "", os.path.basename(p)) or 0)):
        if not re.fullmatch(r"seed\d+", os.path.basename(sd)): continue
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
            t0, t1 = m["source"]["time_first_s"], m["source"]["time_last_s"]
            xg = m["settings"]["ignore_x_below_m"]   # the reservoir gate (the deck's --ignore-x-below)
            if e == "granjump":
                q = gj_flux(os.path.join(sd, e, "flux.csv"), t0, t1)
                nres = reservoir_grains(sorted(glob.glob(os.path.join(sd, e, "snapshots", "*.csv"))), xg)
            else:
                q = lmp_flux(os.path.join(sd, e, "deck", "flux.lammps.txt"), t0, t1)
                nres = reservoir_grains(sorted(glob.glob(os.path.join(sd, e, "deck", "snap.*.txt"))), xg)
            row[e] = {"v": [f(m) for _, f, _ in cols if f] + list(q) + [nres], "wall": w, "cpu": u + s, "t": (t0, t1)}
        if "granjump" in row:
            data.setdefault(c, {})[k] = row
print("Per seed (relative differences (LAMMPS − granjump)/granjump; incoming state at each engine's own jump "
      "start; snapshots at granjump's snapshot times; q_in, q_out: grains per second leaving the reservoir and "
      "beyond the outlet over the snapshot window; reservoir grains: mean count upstream of the reservoir gate in "
      "the snapshots):")
print()
print("| case | seed | engine | " + " | ".join(c for c, _, _ in cols) + " | snapshots t [s] | wall [s] | CPU user+sys [s] |")
print("|" + "---|" * (len(cols) + 6))
for c in cases:
    for k, row in sorted(data.get(c, {}).items()):
        for e in ENG:
            if e not in row:
                print("| %s | %d | %s | " % (c, k, e) + " | ".join("(not run)" for _ in cols) + " | | | |")
                continue
            r = row[e]
            print("| %s | %d | %s | " % (c, k, e) + " | ".join("%.4g" % x for x in r["v"]) +
                  " | %.2f–%.2f | %.1f | %.1f |" % (r["t"] + (r["wall"], r["cpu"])))
        if "lammps" not in row:
            continue
        g, y = row["granjump"]["v"], row["lammps"]["v"]
        print("| %s | %d | LAMMPS vs granjump | " % (c, k) + " | ".join("%+.1f %%" % (100 * (b - a) / a) if a else "n/a"
                                                               for a, b in zip(g, y)) + " | | | |")
summary = {}
for c in cases:
    rows_c = data.get(c, {})
    ys = [k for k in sorted(rows_c) if "lammps" in rows_c[k]]   # seeds with both engines
    if not ys:
        continue
    n = len(ys)
    print()
    print("%s, seeds %s (%d per engine): seed means ± standard error; Δ = mean_LAMMPS/mean_granjump − 1 ± its "
          "standard error √(SE_g² + SE_L²)/mean_granjump; its 95 %% interval with Welch–Satterthwaite degrees of "
          "freedom; p of Welch's t test; a target is met when the whole interval lies inside ±target."
          % (c, ",".join(map(str, ys)), n))
    print()
    print("| quantity | granjump | LAMMPS | Δ of means | 95 % interval of Δ | p (Welch) | target | verdict |")
    print("|---|---|---|---|---|---|---|---|")
    summary[c] = {"seeds": ys}
    names = [name for name, _, _ in cols]
    tgts = [t for _, _, t in cols]
    for j, name in enumerate(names):
        g = [rows_c[k]["granjump"]["v"][j] for k in ys]
        y = [rows_c[k]["lammps"]["v"][j] for k in ys]
        w = welch(g, y)
        mg, sg, my, sy, rel, rel_se = w["mean_g"], w["se_g"], w["mean_y"], w["se_y"], w["rel"], w["rel_se"]
        nu, half, pw = w["nu"], w["half"], w["p"]
        lo, hi = rel - half, rel + half
        tgt = tgts[j]
        if tgt is None:
            verdict, tg = "", ""
        else:
            tg = "±%d %%" % round(100 * tgt)
            verdict = ("not resolved (one seed)" if math.isnan(half) else
                       "met" if -tgt <= lo and hi <= tgt else
                       "missed" if hi < -tgt or lo > tgt else "not resolved (interval crosses the target)")
        if math.isnan(half):   # one seed: no scatter, hence no interval (printed as such, not as nan)
            print("| %s | %.4g | %.4g | %+.1f %% | (one seed) | | %s | %s |" % (name, mg, my, 100 * rel, tg, verdict))
        else:
            print("| %s | %.4g ± %.2g | %.4g ± %.2g | %+.1f ± %.1f %% | %+.1f to %+.1f %% | %.2f | %s | %s |"
                  % (name, mg, sg, my, sy, 100 * rel, 100 * rel_se, 100 * lo, 100 * hi, pw, tg, verdict))
        summary[c][name] = {"granjump": g, "lammps": y, "mean_granjump": mg, "se_granjump": sg, "mean_lammps": my,
                            "se_lammps": sy, "rel_diff_of_means": rel, "rel_diff_se": rel_se, "welch_dof": nu,
                            "ci95_low": lo, "ci95_high": hi, "p_welch": pw, "target": tgt}
    walls = {e: [rows_c[k][e]["wall"] for k in ys] for e in ENG}
    cpus = {e: [rows_c[k][e]["cpu"] for k in ys] for e in ENG}
    print()
    print("Run time per seed (1 granjump thread, %s): wall %s s, CPU %s s (granjump); wall %s s, CPU %s s (LAMMPS)."
          % ("LAMMPS ranks as run", "/".join("%.0f" % x for x in walls["granjump"]), "/".join("%.0f" % x for x in cpus["granjump"]),
             "/".join("%.0f" % x for x in walls["lammps"]), "/".join("%.0f" % x for x in cpus["lammps"])))
    summary[c]["wall_s"] = walls
    summary[c]["cpu_s"] = cpus
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(no_nan(summary), f, indent=1, allow_nan=False)
    f.write("\n")
with open(os.path.join(out, "per_seed.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["case", "seed", "engine", "h_m", "u_m_s", "phi", "F", "L_m", "h2_m", "u_s_m_s", "x_start_m", "x_end_m",
                "q_in_grains_s", "q_out_grains_s", "reservoir_grains", "t_first_s", "t_last_s", "wall_s", "cpu_s"])
    for c in cases:
        for k, row in sorted(data.get(c, {}).items()):
            for e in (x for x in ENG if x in row):
                r = row[e]
                w.writerow([c, k, e] + ["%.6g" % x for x in r["v"]] + ["%.4f" % x for x in r["t"]] +
                           ["%.1f" % r["wall"], "%.1f" % r["cpu"]])
PY

[[ -n $export_dir ]] || exit 0
PYTHONPATH=$here /usr/bin/python3 - "$out" "$export_dir" "${cases[@]}" <<'PY'
# The committable copy: the tables and per-seed outputs, absolute paths cut to file names.
import glob, json, os, re, sys
from seed_stats import copy_relative
out, dest, cases = sys.argv[1], sys.argv[2], sys.argv[3:]
FILES = {"granjump": ("measure.json", "simulate.json", "time.txt"),
         "lammps": ("measure.json", "time.txt", "measure_command.txt")}
def copy(src, dst): copy_relative(src, dst, out)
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
                    copy(src, os.path.join(dest, c, os.path.basename(sd), eng, os.path.basename(name))); n += 1
        log = os.path.join(sd, "lammps", "deck", "lammps.log")   # tens of MB: only its version and result lines
        if os.path.isfile(log):
            keep = []
            with open(log, errors="replace") as f:
                for line in f:
                    if (line.startswith("LAMMPS (") and not keep) or "MPI processor grid" in line or line.startswith("GRANJUMP_PEER "):
                        keep.append(line)
            dst = os.path.join(dest, c, os.path.basename(sd), "lammps", "lammps_log_excerpt.txt")
            with open(dst + ".part", "w") as f: f.writelines(keep)
            os.replace(dst + ".part", dst); n += 1
print("lammps_standing_jump_3d.sh: exported the tables and %d per-seed files to %s" % (n, dest), file=sys.stderr)
PY
