#!/usr/bin/env bash
# The momentum budget of every 2-D case over a long steady window (issue 16 item 2: the residual within 5 % of the
# incoming momentum flux): each case's scene with [output] snapshots = N (default 100, 0.3 s apart, against
# validate's 10), simulated at paper fidelity on 1 thread, then `granjump measure --budget`. Resumable: a case with
# its budget.json is not re-run. Usage (repository root): data/validation/results/budget-long/run.sh BIN RUN [N]
# [CASE ...] (default: every 2-D case of data/validation/index.toml, in its order).
set -euo pipefail
bin=$(realpath "$1"); run=$(realpath -m "$2"); n=${3:-100}
shift $(( $# < 3 ? $# : 3 ))
root=$(cd "$(dirname "$0")/../../../.." && pwd)
mkdir -p "$run"
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=($(grep -E '^name = "2d-' "$root/data/validation/index.toml" | sed 's/name = "\(.*\)"/\1/'))
for c in "${cases[@]}"; do
  [ -s "$run/$c.budget.json" ] && continue
  scene="$root/data/validation/scenes/$c.toml"
  python3 - "$scene" "$run/$c.toml" "$n" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
n = int(sys.argv[3])
s = re.sub(r'^snapshots\s*=.*$', f'snapshots = {n}', s, flags=re.M)
# the snapshots are taken inside [steady] max_time_s: give the longer window its time
m = re.search(r'^max_time_s\s*=\s*([0-9.eE+-]+)', s, flags=re.M)
iv = re.search(r'^snapshot_interval_s\s*=\s*([0-9.eE+-]+)', s, flags=re.M)
extra = max(0, n - 10) * (float(iv.group(1)) if iv else 0.3)
if m:
    s = s[:m.start(1)] + repr(float(m.group(1)) + extra) + s[m.end(1):]
open(sys.argv[2], 'w').write(s)
PY
  rm -rf "$run/$c"
  (cd "$run" && "$bin" simulate --scene "$run/$c.toml" --fidelity paper --threads 1 --snapshots "$run/$c" \
      --format json > "$run/$c.simulate.json" 2> "$run/$c.log") || { echo "$c: no steady jump (see $run/$c.log)"; continue; }
  "$bin" measure --snapshots "$run/$c" --budget --format json > "$run/$c.budget.tmp" 2>> "$run/$c.log" &&
    mv "$run/$c.budget.tmp" "$run/$c.budget.json"
  echo "$c: $(python3 -c "import json; b=json.load(open('$run/$c.budget.json'))['budget']['x_momentum']; print(f\"residual {100*b['residual_over_flux_in']:+.1f} % (s.e. {100*b['residual_standard_error']/b['flux_in']:.1f} %)\")")"
done
