#!/usr/bin/env bash
# interrupt_validate.sh GRANJUMP INDEX SIG [short]: nothing lost for `granjump validate` (issue 8, item 5).
#  1. An uninterrupted run of every case of INDEX (tests/stress/interrupt/index.toml: tiny scenes, a few
#     seconds each, one thread, so the DEM is deterministic) gives the reference results.csv.
#  2. Runs killed with SIG (INT or TERM) at spread-out moments: each must exit 128 + signal with one line
#     naming the signal, and leave only complete files: no temporary (*.tmp.*), every CSV and JSON parses,
#     every snapshot directory with a snapshots.toml lists exactly its complete snapshot CSVs, a case with
#     result.csv has a complete case directory; a case without result.csv is incomplete by definition.
#  3. Each killed run is resumed: the resume must say it skipped the finished cases and must end with a
#     results.csv whose rows are bit-identical to the reference's.
set -u
gj=$1 index=$2 sig=$3
py=/usr/bin/python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
args=(validate --all --index "$index" --threads 1 --fidelity quick)
# exit 4 (a paper fact failed) is normal for three tiny cases: validate's verdicts are not under test here
ok_rc() { [[ $1 == 0 || $1 == 4 ]]; }

check_dir() {  # check_dir DIR: every file complete
  "$py" - "$1" <<'PY' || return 1
import csv, json, os, sys, tomllib
root = sys.argv[1]
bad = []
for base, dirs, files in os.walk(root):
    for f in files:
        p = os.path.join(base, f)
        if ".tmp." in f:
            bad.append(f"temporary file left: {p}")
        elif f.endswith(".json"):
            try:
                json.load(open(p))
            except Exception as e:
                bad.append(f"{p}: not valid JSON ({e})")
        elif f.endswith(".csv"):
            rows = list(csv.reader(open(p)))
            if not rows or any(len(r) != len(rows[0]) for r in rows) or not open(p).read().endswith("\n"):
                bad.append(f"{p}: not a complete CSV")
        elif f.endswith(".toml"):
            try:
                tomllib.load(open(p, "rb"))
            except Exception as e:
                bad.append(f"{p}: not valid TOML ({e})")
    if "snapshots.toml" in files:
        listed = {s["file"] for s in tomllib.load(open(os.path.join(base, "snapshots.toml"), "rb"))["snapshot"]}
        present = {f for f in files if f.startswith("snap_") and f.endswith(".csv")}
        if listed != present:
            bad.append(f"{base}: snapshots.toml lists {sorted(listed)} but the directory holds {sorted(present)}")
cases = os.path.join(root, "cases")
for c in sorted(os.listdir(cases)) if os.path.isdir(cases) else []:
    cd = os.path.join(cases, c)
    if os.path.exists(os.path.join(cd, "result.csv")):
        for need in ("simulate.json", "measure.json", "flux.csv", "snapshots/snapshots.toml"):
            if not os.path.exists(os.path.join(cd, need)):
                bad.append(f"{cd}: has result.csv but no {need}")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
}

# The case rows of a results.csv, sorted, without the wall_time_s column (the one that is not a result of the
# simulation but of the machine's load); every other column must be bit-identical.
rows() {
  "$py" - "$1" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
w = rows[0].index("wall_time_s")
for r in sorted(rows[1:]):
    print(",".join(v for i, v in enumerate(r) if i != w))
PY
}

start=$(date +%s.%N)
"$gj" "${args[@]}" --results "$dir/reference" >"$dir/ref.out" 2>"$dir/ref.err"
rc=$?
ok_rc $rc || { echo "FAIL: reference run exited $rc"; cat "$dir/ref.err"; exit 1; }
full=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
ncases=$(tail -n +2 "$dir/reference/results.csv" | wc -l)
[[ $ncases -ge 2 ]] || { echo "FAIL: the reference run measured only $ncases case(s); expected >= 2"; cat "$dir/ref.err"; exit 1; }
check_dir "$dir/reference" || exit 1
echo "reference run: $full s wall, $ncases cases measured"

want=$((128 + $(kill -l "$sig")))
mapfile -t names < <(sed -n 's/^name = "\(.*\)"$/\1/p' "$index")
[[ ${#names[@]} -ge 3 ]] || { echo "FAIL: $index has ${#names[@]} cases, expected 3"; exit 1; }
# Kill moments, chosen by what the run has written (so that they do not depend on the machine's load):
# "FILE[+SECONDS]": SIG once FILE exists under the results directory (then SECONDS later).
moments=("cases+0.05"                                  # early in the first case (settling)
         "cases/${names[0]}/snapshots/snap_0002.csv"    # while the first case writes snapshots
         "cases/${names[0]}/result.csv"                # as soon as the first case has finished
         "cases/${names[1]}+0.3"                        # within the second case's DEM run
         "cases/${names[2]}/snapshots/snap_0005.csv")   # while the third case writes snapshots
# A fourth argument "short": only the 2nd, 3rd and 5th moments (the SIGINT variant, to keep CI time small).
[[ ${4:-} == short ]] && moments=("${moments[1]}" "${moments[2]}" "${moments[4]}")
n=0 skipped_total=0
for moment in "${moments[@]}"; do
  file=${moment%+*} delay=0
  [[ $moment == *+* ]] && delay=${moment#*+}
  out="$dir/run-$n"
  "$gj" "${args[@]}" --results "$out" >"$out.out" 2>"$out.err" &
  pid=$!
  while [[ ! -e $out/$file ]] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done
  sleep "$delay"
  kill -s "$sig" "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  rc=$?
  frac="moment $moment"
  n=$((n + 1))
  last=$(tail -n 1 "$out.err")
  if [[ $rc == "$want" ]]; then
    [[ $last == *"interrupted by SIG$sig"*"run the same command again to resume"* ]] ||
      { echo "FAIL: SIG$sig at $frac: last stderr line is '$last'"; exit 1; }
  elif ! ok_rc $rc; then
    echo "FAIL: SIG$sig at $frac: exit code $rc, expected $want (or a finished run)"; cat "$out.err"; exit 1
  fi
  check_dir "$out" || { echo "  (after SIG$sig at $frac)"; exit 1; }
  done_before=$(ls "$out"/cases/*/result.csv 2>/dev/null | wc -l)
  "$gj" "${args[@]}" --results "$out" >"$out.resume.out" 2>"$out.resume.err"
  rc=$?
  ok_rc $rc || { echo "FAIL: resume after SIG$sig at $frac exited $rc"; cat "$out.resume.err"; exit 1; }
  skipped=$(grep -c "result exists, not re-run" "$out.resume.err")
  [[ $skipped == "$done_before" ]] ||
    { echo "FAIL: $done_before case(s) had finished before SIG$sig at $frac, the resume skipped $skipped"; exit 1; }
  check_dir "$out" || exit 1
  if ! cmp -s <(rows "$out/results.csv") <(rows "$dir/reference/results.csv"); then
    echo "FAIL: after SIG$sig at $frac and a resume, results.csv differs from the uninterrupted run:"
    diff <(rows "$out/results.csv") <(rows "$dir/reference/results.csv") | head -20
    exit 1
  fi
  skipped_total=$((skipped_total + skipped))
  echo "SIG$sig at $frac: $done_before case(s) had finished (skipped on resume), rows identical; the killed run said: $last"
done
[[ $skipped_total -ge 3 ]] || { echo "FAIL: the resumes skipped only $skipped_total finished case(s) in all"; exit 1; }
echo "ok: $n runs killed by SIG$sig, every file complete, $skipped_total finished cases skipped on resume, results identical"
