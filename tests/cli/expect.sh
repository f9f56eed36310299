#!/usr/bin/env bash
# expect.sh RC REGEX CMD...: run CMD, require exit code RC and REGEX (grep -E) in stdout+stderr.
set -u
want_rc=$1 regex=$2
shift 2
out=$("$@" 2>&1)
rc=$?
if [[ $rc -ne $want_rc ]]; then
  printf 'expected exit code %s, got %s\n%s\n' "$want_rc" "$rc" "$out"
  exit 1
fi
if ! grep -Eq -- "$regex" <<<"$out"; then
  printf 'output does not match /%s/:\n%s\n' "$regex" "$out"
  exit 1
fi
if grep -Eiq -- '(^|[^a-z])nan([^a-z]|$)' <<<"$out" && [[ "$regex" != *nan* ]]; then
  printf 'output contains NaN:\n%s\n' "$out"
  exit 1
fi
echo "ok: exit $rc, matched /$regex/"
