#!/usr/bin/env bash
# The shipped DEM-calibrated sets are what `granjump calibrate` gives on the committed results table each names
# (provenance.data_file: the 2-D set data/validation/results/calibration/results.csv, the 3-D set the paper-fidelity
# runs of data/validation/results/paper-3d/results.csv): re-fit each dimension into a scratch file and compare
# alpha, beta, gamma and gamma_log_sd with data/coefficients/dem-<dim>.toml (files keep 7 / 6 digits).
#   calibration_reproduces.sh GRANJUMP REPO_ROOT OUTDIR
set -euo pipefail
gj=$1 root=$2 out=$3
mkdir -p "$out"
for dim in 2d 3d; do
  data=$(/usr/bin/python3 -c "import sys, tomllib; print(tomllib.load(open(sys.argv[1], 'rb'))['provenance']['data_file'])" \
         "$root/data/coefficients/dem-$dim.toml")
  "$gj" calibrate --data "$root/$data" --dim "$dim" --name dem \
    --case-set "$root/data/validation/index.toml" --out "$out/dem-$dim.toml" > "$out/calibrate-$dim.log"
  /usr/bin/python3 - "$out/dem-$dim.toml" "$root/data/coefficients/dem-$dim.toml" <<'PY'
import sys, tomllib
fit, shipped = (tomllib.load(open(p, "rb")) for p in sys.argv[1:3])
bad = [k for k in ("alpha", "beta", "gamma", "gamma_log_sd") if abs(fit[k] / shipped[k] - 1) > 2e-6]
print(f"{shipped['dim']}: refit gamma {fit['gamma']} beta {fit['beta']} vs shipped {shipped['gamma']} {shipped['beta']}")
if bad or shipped["status"] != "calibrated" or fit["provenance"]["cases"] != shipped["provenance"]["cases"]:
    sys.exit(f"FAIL: {sys.argv[2]} does not match the refit ({bad or 'status/cases'})")
PY
done
