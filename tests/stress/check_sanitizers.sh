#!/usr/bin/env bash
# check_sanitizers.sh CLANGXX: the normal test suite fails if the sanitizer/fuzz job could not run
# (issue 8): clang++ must build and run a libFuzzer target with ASan + UBSan, and ASan and UBSan must
# actually catch a heap overflow and a signed overflow (a runtime that links but reports nothing
# would let the sanitizer job pass vacuously).
set -u
cxx=${1:-}
if [[ -z $cxx || ! -x $cxx ]]; then
  echo "clang++ not found: install clang and libclang-rt-14-dev (./quickstart installs them)"
  exit 1
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/fuzz.cpp" <<'CPP'
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) { return n > 0 && d[0] == 'x' ? 0 : 0; }
CPP
cat >"$dir/heap.cpp" <<'CPP'
#include <cstdlib>
int main(int argc, char**) { int* p = static_cast<int*>(std::malloc(4 * sizeof(int))); int v = p[argc + 3]; std::free(p); return v; }
CPP
cat >"$dir/ub.cpp" <<'CPP'
#include <climits>
int main(int argc, char**) { int x = INT_MAX - 1 + argc; return x + argc > 0 ? 0 : 1; }
CPP
flags=(-fsanitize=address,undefined -fno-sanitize-recover=all -O1)
"$cxx" "${flags[@]}" -fsanitize=fuzzer "$dir/fuzz.cpp" -o "$dir/fuzz" 2>"$dir/log" ||
  { echo "clang++ cannot link a libFuzzer target (libclang-rt-14-dev missing?):"; cat "$dir/log"; exit 1; }
"$dir/fuzz" -runs=100 >"$dir/log" 2>&1 || { echo "the libFuzzer target does not run:"; cat "$dir/log"; exit 1; }
"$cxx" "${flags[@]}" "$dir/heap.cpp" -o "$dir/heap" && "$cxx" "${flags[@]}" "$dir/ub.cpp" -o "$dir/ub" ||
  { echo "clang++ cannot build with -fsanitize=address,undefined"; exit 1; }
if "$dir/heap" >"$dir/log" 2>&1 || ! grep -q "AddressSanitizer: heap-buffer-overflow" "$dir/log"; then
  echo "AddressSanitizer did not catch a heap overflow:"; cat "$dir/log"; exit 1
fi
if "$dir/ub" >"$dir/log" 2>&1 || ! grep -q "runtime error: signed integer overflow" "$dir/log"; then
  echo "UndefinedBehaviorSanitizer did not stop at a signed overflow:"; cat "$dir/log"; exit 1
fi
echo "ok: $cxx builds libFuzzer targets; ASan and UBSan catch and abort"
