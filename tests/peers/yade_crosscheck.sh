#!/usr/bin/env bash
# Engine cross-check of issue 6, item 7: the same 2-D standing-jump scene in granjump and in YADE (the
# paper's engine), both measured by the same pipeline (`granjump measure --format json`, default options as
# `granjump validate` uses them), printed as a markdown table with the relative differences (YADE vs
# granjump) and each engine's wall and CPU time. Not part of ctest: it takes minutes per case.
#
#   tests/peers/yade_crosscheck.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--outlet replay|control]
#                                  [--table-only] CASE...
#
# CASE: a case name of data/validation/index.toml (its scene is data/validation/scenes/CASE.toml).
# --out DIR (default yade-crosscheck/ in the current directory) receives per case:
#   CASE/initial.csv           the reservoir lattice granjump starts from (`simulate --write-initial`)
#   CASE/granjump/{simulate.json,flux.csv,snapshots/,measure.json,time.txt}
#   CASE/yade/{run.json,flux.csv,snapshots/,measure.json,time.txt,yade.log}
# and table.md (the table printed at the end). --table-only: run nothing, print the table of what --out
# already holds (e.g. after a YADE run started by hand with the same inputs). --granjump BIN defaults to $GRANJUMP, else build/app/granjump
# of the source tree. --fidelity defaults to paper (the scene files are written at paper fidelity; YADE runs
# the scene file's values, so only paper compares like with like).
# How YADE runs the scene and what differs from granjump: tests/peers/yade_standing_jump.py (header).
# The outlet gate in YADE replays granjump's recorded opening (flux.csv; --outlet control: granjump's
# controller acting on YADE's own jump instead), the snapshots start when granjump's did (its first strict
# steady sample) and are 0.3 s apart, as granjump's.
# Needs: yade (Debian), /usr/bin/time, /usr/bin/python3.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
out=yade-crosscheck
gj=${GRANJUMP:-$root/build/app/granjump}
fidelity=paper
outlet=replay
table_only=0
cases=()
while (($#)); do
  case $1 in
    --out) out=${2:?--out needs a directory}; shift 2 ;;
    --granjump) gj=${2:?--granjump needs a path}; shift 2 ;;
    --fidelity) fidelity=${2:?--fidelity needs a level}; shift 2 ;;
    --outlet) outlet=${2:?--outlet needs replay or control}; shift 2 ;;
    --table-only) table_only=1; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "yade_crosscheck.sh: unknown option '$1' (valid: --out, --granjump, --fidelity, --outlet, --table-only)" >&2; exit 2 ;;
    *) cases+=("$1"); shift ;;
  esac
done
if ((${#cases[@]} == 0)); then
  echo "usage: tests/peers/yade_crosscheck.sh [--out DIR] [--granjump BIN] [--fidelity LEVEL] [--outlet replay|control] [--table-only] CASE..." >&2
  exit 2
fi
[[ -x $gj ]] || { echo "yade_crosscheck.sh: granjump binary '$gj' not found (build it or give --granjump)" >&2; exit 2; }
command -v yade >/dev/null || { echo "yade_crosscheck.sh: yade not installed (Debian: apt-get install yade)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "yade_crosscheck.sh: /usr/bin/time not found (Debian: apt-get install time)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)

for c in "${cases[@]}"; do
  ((table_only)) && break
  scene=$root/data/validation/scenes/$c.toml
  [[ -f $scene ]] || { echo "yade_crosscheck.sh: case '$c': no scene $scene (cases: data/validation/index.toml)" >&2; exit 2; }
  d=$out/$c
  rm -rf "$d"
  mkdir -p "$d/granjump" "$d/yade"
  echo "== $c: granjump (fidelity $fidelity, 1 thread)" >&2
  "$gj" simulate --scene "$scene" --fidelity "$fidelity" --write-initial "$d/initial.csv" --steps 0 2>/dev/null
  # time.txt: wall user sys [s]
  /usr/bin/time -f "%e %U %S" -o "$d/granjump/time.txt" \
    "$gj" simulate --scene "$scene" --fidelity "$fidelity" --threads 1 --snapshots "$d/granjump/snapshots" \
    --flux-csv "$d/granjump/flux.csv" --no-progress --format json >"$d/granjump/simulate.json"
  echo "== $c: YADE (same initial grains, outlet: $outlet)" >&2
  /usr/bin/time -f "%e %U %S" -o "$d/yade/time.txt" \
    yade -n -x "$here/yade_standing_jump.py" "$scene" "$d/yade" --gate-schedule "$d/granjump/flux.csv" \
    --initial "$d/initial.csv" --outlet "$outlet" >"$d/yade/yade.log" 2>&1 || { echo "yade_crosscheck.sh: YADE failed, see $d/yade/yade.log" >&2; exit 1; }
  for e in granjump yade; do
    "$gj" measure --snapshots "$d/$e/snapshots" --format json >"$d/$e/measure.json" \
      || echo "yade_crosscheck.sh: $c: measure of the $e snapshots failed (exit $?)" >&2
  done
done

/usr/bin/python3 - "$out" "${cases[@]}" <<'EOF' | tee "$out/table.md"
import csv, json, os, sys
out, cases = sys.argv[1], sys.argv[2:]
def load(p):
    try:
        with open(p) as f: return json.load(f)
    except (OSError, ValueError): return None
def flux_drift(p, start):   # min and max of the smoothed jump position from the first snapshot on [m]
    xs = []
    with open(p, newline="") as f:
        for r in csv.DictReader(f):
            if float(r["time_s"]) >= start - 1e-9: xs.append(float(r["jump_x_smooth_m"]))
    return (min(xs), max(xs)) if xs else (float("nan"), float("nan"))
cols = [("h [m]", lambda m: m["incoming"]["h_m"]), ("ū [m/s]", lambda m: m["incoming"]["u_m_s"]),
        ("φ̄", lambda m: m["incoming"]["phi"]), ("u_s [m/s]", lambda m: m["incoming"]["slip_velocity_m_s"]),
        ("F", lambda m: m["froude"]["F"]), ("F_s", lambda m: m["froude"]["Fs"]),
        ("L [m]", lambda m: m["jump"]["length_m"]), ("x start [m]", lambda m: m["jump"]["start_m"]),
        ("x end [m]", lambda m: m["jump"]["end_m"])]
print("| case | engine | " + " | ".join(c for c, _ in cols) + " | jump x during snapshots [m] | wall [s] | CPU user+sys [s] |")
print("|" + "---|" * (len(cols) + 5))
for c in cases:
    vals = {}
    for e in ("granjump", "yade"):
        m = load(os.path.join(out, c, e, "measure.json"))
        with open(os.path.join(out, c, e, "time.txt")) as f:
            w, u, s = (float(x) for x in f.read().split()[-3:])
        if e == "granjump":
            sim = load(os.path.join(out, c, e, "simulate.json"))
            start = sim["times"]["strict_steady_s"] if sim and sim["times"]["strict_steady_s"] is not None else 0.0
        lo, hi = flux_drift(os.path.join(out, c, e, "flux.csv"), start)
        v = [f(m) if m else float("nan") for _, f in cols]
        vals[e] = v
        print("| %s | %s | " % (c, e) + " | ".join("%.4g" % x for x in v) +
              " | %.2f–%.2f | %.1f | %.1f |" % (lo, hi, w, u + s))
    g, y = vals["granjump"], vals["yade"]
    print("| %s | YADE vs granjump | " % c + " | ".join("%+.1f %%" % (100 * (b - a) / a) if a else "n/a"
                                                     for a, b in zip(g, y)) + " | | | |")
print()
print("Relative differences are (YADE − granjump)/granjump; incoming state (h, ū, φ̄, u_s, F, F_s) at each "
      "engine's own jump start. Snapshots: 10, 0.3 s apart, from granjump's first strict steady sample.")
EOF
