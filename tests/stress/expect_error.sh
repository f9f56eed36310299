#!/usr/bin/env bash
# expect_error.sh RC REGEX CMD...: the bad-input contract (issue 8, item 4). Run CMD; require exit
# code RC, nothing on stdout, exactly one line on stderr, that line matching REGEX (grep -E) and
# containing no NaN or inf as a number.
set -u
want_rc=$1 regex=$2
shift 2
err=$(mktemp) out=$(mktemp)
trap 'rm -f "$err" "$out"' EXIT
"$@" >"$out" 2>"$err"
rc=$?
fail() { printf '%s\nstdout:\n%s\nstderr:\n%s\n' "$1" "$(cat "$out")" "$(cat "$err")"; exit 1; }
[[ $rc -eq $want_rc ]] || fail "expected exit code $want_rc, got $rc"
[[ ! -s $out ]] || fail "expected nothing on stdout"
lines=$(wc -l <"$err")
[[ $lines -eq 1 && -n $(head -c1 "$err") ]] || fail "expected exactly one line on stderr, got $lines"
grep -Eq -- "$regex" "$err" || fail "stderr does not match /$regex/"
if grep -Eiq -- '(^|[^a-z])(nan|inf)([^a-z]|$)' "$err" && [[ "$regex" != *nan* && "$regex" != *inf* ]]; then
  fail "stderr prints NaN or inf"
fi
echo "ok: exit $rc, one line: $(cat "$err")"
