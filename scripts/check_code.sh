#!/usr/bin/env bash
# Checks on the code itself: (1) the C++ tests and chute_sim built with AddressSanitizer + UBSan and
# -Wall -Wextra -Wpedantic -Werror (build/asan, GCC, -O1, portable: CHUTE_NATIVE=OFF), run by ctest;
# (2) the libFuzzer target for the scenario parser (build/fuzz, Clang), first on every stored
# regression input, then fuzzing for a bounded time from the shipped scenarios and tests/fuzz/seeds.
# Fails on any warning, failed test, sanitizer report (leaks included), fuzzer crash, hang or timeout.
# Usage: bash scripts/check_code.sh            (after scripts/setup.sh --test, which installs Clang)
#   CHUTE_FUZZ_SECONDS=60   how long to fuzz (0: only the regression inputs)
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds="${CHUTE_FUZZ_SECONDS:-60}"
jobs="$(nproc)"
start=$SECONDS
# through ccache where it is installed (the test set-up): unchanged sources are not compiled again
if command -v ccache >/dev/null; then export CMAKE_CXX_COMPILER_LAUNCHER=ccache; fi

# Every sanitizer report is fatal and names its stack; leaks are reported at exit.
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

echo "== sanitizer and -Werror build (build/asan)"
cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCHUTE_NATIVE=OFF -DCHUTE_SANITIZE=ON -DCHUTE_WERROR=ON -DCHUTE_BUILD_PYTHON=OFF >/dev/null
cmake --build build/asan -j "$jobs"
# the packaging tests (cmake.*) build a consumer without sanitizers: run once, by scripts/test.sh
ctest --test-dir build/asan --output-on-failure -j "$jobs" -E "^cmake\\."

echo "== fuzzing the scenario parser (build/fuzz, ${fuzz_seconds} s)"
cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCHUTE_NATIVE=OFF -DCHUTE_WERROR=ON \
  -DCHUTE_BUILD_TESTS=OFF -DCHUTE_BUILD_APPS=OFF -DCHUTE_BUILD_PYTHON=OFF -DCHUTE_BUILD_FUZZ=ON >/dev/null
cmake --build build/fuzz -j "$jobs" --target fuzz_scenario
fuzzer=build/fuzz/fuzz_scenario
# -timeout: one input may take 10 s at most (the slowest legitimate one, t_end = 2655 s with its 10 000
# default snapshots written and read back, takes about 2 s); -rss_limit_mb: no input may need 2 GB.
limits=(-timeout=10 -rss_limit_mb=2048)

# Every input that once failed must now pass (one run each).
"$fuzzer" "${limits[@]}" tests/fuzz/regressions/*

if [ "$fuzz_seconds" -gt 0 ]; then
  # The first directory collects what the fuzzer finds (kept between local runs); the others are seeds.
  mkdir -p build/fuzz/corpus build/fuzz/artifacts
  "$fuzzer" "${limits[@]}" -max_total_time="$fuzz_seconds" -max_len=4096 -dict=tests/fuzz/scenario.dict \
    -artifact_prefix=build/fuzz/artifacts/ -print_final_stats=1 \
    build/fuzz/corpus scenarios tests/fuzz/seeds tests/fuzz/regressions 2>build/fuzz/fuzz.log || {
    tail -n 60 build/fuzz/fuzz.log
    echo "fuzz_scenario failed: the input is in build/fuzz/artifacts/ (store it in tests/fuzz/regressions/)" >&2
    exit 1
  }
  grep -E "^(Done|stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb)" build/fuzz/fuzz.log
fi
echo "check_code: passed in $((SECONDS - start)) s"
