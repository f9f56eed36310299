#!/usr/bin/env bash
# design_resume.sh GRANJUMP CASE OUTDIR: validate --design resumes a finished run of the same scene (run-K/run.json
# and a byte-identical run-K/scene.toml) instead of simulating it again, with the same measured L and h2; a run
# whose scene changed is simulated again.
set -u
gj=$1 case=$2 out=$3
rm -rf "$out"
j() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['measured']['L_m'], d['measured']['h2_m'], d['achieved']['F'])" "$1"; }
"$gj" validate --design "$case" --tuning-runs 1 --results "$out" >/dev/null 2>"$out.1.err" || { echo "first run failed"; cat "$out.1.err"; exit 1; }
first=$(j "$out/design.json")
grep -q "inlet h = " "$out.1.err" || { echo "the first invocation printed no simulated run"; exit 1; }
grep -q "resumed" "$out.1.err" && { echo "the first invocation claims a resumed run"; exit 1; }
# (the case named by another path: the scene's header comment differs, the scene does not)
"$gj" validate --design "$(dirname "$case")/./$(basename "$case")" --tuning-runs 1 --results "$out" >/dev/null 2>"$out.2.err" || { echo "second run failed"; cat "$out.2.err"; exit 1; }
grep -q "run 1 (seed 1): resumed from" "$out.2.err" || { echo "the second invocation simulated again:"; cat "$out.2.err"; exit 1; }
grep -q "inlet h = " "$out.2.err" && { echo "the resumed invocation ran the DEM"; exit 1; }
second=$(j "$out/design.json")
[ "$first" = "$second" ] || { echo "resumed L, h2, F $second differ from the run's $first"; exit 1; }
# a changed scene (here its seed line) is not the run that finished: simulated again
sed -i 's/^seed = 1$/seed = 7/' "$out/run-1/scene.toml"
"$gj" validate --design "$case" --tuning-runs 1 --results "$out" >/dev/null 2>"$out.3.err" || { echo "third run failed"; cat "$out.3.err"; exit 1; }
grep -q "resumed" "$out.3.err" && { echo "a run with a changed scene.toml was resumed"; exit 1; }
grep -q "^seed = 1$" "$out/run-1/scene.toml" || { echo "the re-simulated run did not rewrite its scene"; exit 1; }
echo "ok: resumed L, h2, F = $second; a changed scene re-simulated"
