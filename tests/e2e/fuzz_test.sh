#!/usr/bin/env bash
# Builds the protocol parser's libFuzzer target (fuzz/protocol_fuzz.cpp) with clang++, AddressSanitizer
# and UndefinedBehaviorSanitizer, and runs it for a bounded time on the seed corpus of fuzz/corpus.
# Reports the executions and the crashes. ARMREHAB_FUZZ_SECONDS (default 20) sets the time,
# FUZZ_CXX the compiler (default clang++). Usage: ARMREHAB=path/to/armrehab bash fuzz_test.sh
SUITE=fuzz
source "$(dirname "$0")/lib.sh"

src=${ARMREHAB_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
seconds=${ARMREHAB_FUZZ_SECONDS:-20}
cxx=${FUZZ_CXX:-clang++}

if ! command -v "$cxx" >/dev/null 2>&1; then
  fail "clang++ is installed" "install clang and libclang-rt-14-dev (scripts/install-deps.sh)"
  finish
  exit
fi

# Build: the parser and its fuzz target only, nothing else of the stack.
if "$cxx" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$src/include" "$src/fuzz/protocol_fuzz.cpp" "$src/src/server/protocol.cpp" \
  -o "$tmp/protocol_fuzz" 2>"$tmp/build.log"; then
  pass "protocol_fuzz builds with clang++ -fsanitize=fuzzer,address,undefined"
else
  fail "protocol_fuzz builds" "$(tail -n 5 "$tmp/build.log")"
  finish
  exit
fi

# Run on a copy of the corpus, so that new inputs stay out of the source tree.
cp -r "$src/fuzz/corpus" "$tmp/corpus"
mkdir -p "$tmp/artifacts"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$tmp/protocol_fuzz" -max_total_time="$seconds" -max_len=8192 -print_final_stats=1 \
  -dict="$src/fuzz/protocol.dict" -artifact_prefix="$tmp/artifacts/" "$tmp/corpus" \
  >"$tmp/fuzz.log" 2>&1
status=$?
executions=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$tmp/fuzz.log" | grep -o '[0-9]*$')
crashes=$(find "$tmp/artifacts" -type f | wc -l)
echo "fuzz: ${executions:-0} executions in ${seconds} s, $crashes crashes, exit $status"
if [[ $status -eq 0 && $crashes -eq 0 && ${executions:-0} -gt 0 ]]; then
  pass "no crash, leak or sanitizer error in ${executions} executions"
else
  fail "fuzzing found a problem" "$(grep -m 3 -E 'ERROR|runtime error|SUMMARY' "$tmp/fuzz.log")"
  for f in "$tmp/artifacts"/*; do
    [[ -f $f ]] && echo "crashing input ($f): $(head -c 300 "$f" | od -c | head -n 5)"
  done
fi
finish
