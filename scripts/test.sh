#!/usr/bin/env bash
# Installs chute with the test set-up and runs every test: the C++ suite (GoogleTest and the packaging
# tests through ctest), then side by side, each into its own log under build/logs (printed whole when
# it ends): pytest followed by the documentation build with the tutorial executed (scripts/docs.sh,
# warnings as errors); the checks on the code itself (scripts/check_code.sh: sanitizers, -Werror, the
# scenario fuzzer for 60 s); the lint and format checks (scripts/lint.sh). Fails if any of them fails.
# Compiles through ccache (scripts/setup.sh --test installs it): unchanged sources are not compiled again.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
export CMAKE_CXX_COMPILER_LAUNCHER=ccache
start=$SECONDS
cmake -S . -B build/tests -DCMAKE_BUILD_TYPE=Release -DCHUTE_BUILD_PYTHON=OFF >/dev/null
cmake --build build/tests -j "$(nproc)"
echo "test build: $((SECONDS - start)) s"
ctest --test-dir build/tests --output-on-failure -j "$(nproc)"

# Independent jobs in parallel: pytest and the docs run on one core, while the other compiles.
mkdir -p build/logs
pids=() names=()
job() {  # job NAME COMMAND...: runs COMMAND in the background, its output into build/logs/NAME.log
  local name=$1
  shift
  ("$@") >"build/logs/$name.log" 2>&1 &
  pids+=($!) names+=("$name")
}
job python bash -c 'PATH="$PWD/.venv/bin:$PATH" .venv/bin/python -m pytest && bash scripts/docs.sh'
job check_code bash scripts/check_code.sh
job lint bash scripts/lint.sh
failed=()
for i in "${!pids[@]}"; do
  status=0
  wait "${pids[$i]}" || status=$?
  echo "== ${names[$i]} (exit $status)"
  cat "build/logs/${names[$i]}.log"
  [ "$status" -eq 0 ] || failed+=("${names[$i]}")
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "test.sh: failed: ${failed[*]} (logs in build/logs)" >&2
  exit 1
fi
echo "test.sh: everything passed in $((SECONDS - start)) s after the set-up"
