#!/usr/bin/env bash
# CI end to end (issue 6, item 8): the quick 2-D case simulated -> measured -> compared.
#   quick_case.sh GRANJUMP REFERENCE_RESULT_CSV OUTDIR
# Runs `granjump validate --case 2d-z24-mb024-H10 --fidelity quick`, then checks the measured L/h lies in
# the paper's 2-D range (0 < L/h <= 58.5 = 45 x 1.3, sec. 4.3, the range_2d rule of manuals/validation.md)
# and within 25 % of the committed reference (data/validation/results/quick/): the run is bit-reproducible
# on one build, and 25 % is two standard deviations of L over initial-lattice seeds at paper fidelity
# (12 %, tests/bench/fidelity_table.sh), the spread another compiler's different realisation could show.
set -euo pipefail
gj=$1 ref=$2 out=$3
rm -rf "$out"
"$gj" validate --case 2d-z24-mb024-H10 --fidelity quick --threads 1 --results "$out" > "$out.log" 2>&1 ||
  { cat "$out.log"; echo "quick_case: granjump validate failed"; exit 1; }
/usr/bin/python3 - "$out/results.csv" "$ref" <<'PY'
import csv, sys
def row(path):
    rows = [r for r in csv.DictReader(l for l in open(path) if not l.startswith("#"))]
    assert len(rows) == 1, f"{path}: expected one row, got {len(rows)}"
    return rows[0]
got, ref = row(sys.argv[1]), row(sys.argv[2])
lh, lh_ref = float(got["L_over_h"]), float(ref["L_over_h"])
F, F_ref = float(got["F"]), float(ref["F"])
print(f"quick case 2d-z24-mb024-H10: L/h = {lh:.4f} (reference {lh_ref:.4f}, {100 * (lh / lh_ref - 1):+.2f} %), "
      f"F = {F:.4f} (reference {F_ref:.4f}), L = {float(got['L_m']):.4f} m")
ok = True
if not (0 < lh <= 58.5):
    print(f"FAIL: L/h = {lh:.4g} outside the paper's 2-D range (0, 58.5]"); ok = False
if abs(lh / lh_ref - 1) > 0.25:
    print(f"FAIL: L/h differs from the reference by more than 25 %"); ok = False
if abs(F / F_ref - 1) > 0.10:
    print(f"FAIL: F differs from the reference by more than 10 %"); ok = False
sys.exit(0 if ok else 1)
PY
