#!/usr/bin/env bash
# run_fuzzers.sh BUILD_DIR [SECONDS]: fuzz every target listed in BUILD_DIR/fuzz-targets.txt (written by
# tests/fuzz/CMakeLists.txt in a -DGRANJUMP_FUZZ=ON build) for SECONDS each (default 30, at most 60),
# starting from its committed seed corpus. Fails on any crash, sanitizer report, leak, timeout (a
# single input running > 10 s: a hang) or out-of-memory. New inputs go to a scratch corpus, never into
# the committed one; a crashing input is kept in BUILD_DIR/fuzz-artifacts/. Prints executions per target.
set -euo pipefail
build=$(cd "$1" && pwd)
seconds=${2:-30}
((seconds <= 60)) || { echo "run_fuzzers.sh: at most 60 s per target (asked $seconds)" >&2; exit 2; }
list="$build/fuzz-targets.txt"
[[ -s $list ]] || { echo "run_fuzzers.sh: no $list; configure with -DGRANJUMP_FUZZ=ON" >&2; exit 2; }
data=$(cd "$(dirname "$0")/../../data" && pwd)
artifacts="$build/fuzz-artifacts"
mkdir -p "$artifacts"
status=0
while IFS=: read -r exe seeds dict; do
  [[ -n $exe ]] || continue
  name=$(basename "$exe")
  scratch=$(mktemp -d)
  log="$build/$name.fuzz.log"
  rc=0
  # -timeout: one input > 10 s is a hang; -rss_limit_mb: runaway allocation; -error_exitcode: any crash.
  GRANJUMP_DATA_DIR="$data" "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -error_exitcode=77 -timeout_exitcode=78 -print_final_stats=1 -dict="$dict" \
    -artifact_prefix="$artifacts/$name-" "$scratch" "$seeds" >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rm -rf "$scratch"
  if ((rc != 0)); then
    echo "FAIL $name: exit $rc after $execs executions; log $log, inputs in $artifacts" >&2
    grep -E 'ERROR|SUMMARY|contract violated|runtime error' "$log" | head -5 >&2 || true
    status=1
  else
    echo "ok   $name: $execs executions in $seconds s, no crash, no sanitizer report, no hang"
  fi
done <"$list"
exit $status
