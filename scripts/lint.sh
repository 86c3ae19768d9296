#!/usr/bin/env bash
# Lint and format checks, configured in .clang-format, .clang-tidy and pyproject.toml ([tool.ruff],
# [tool.mypy]): clang-format (every C++ file, no change allowed), clang-tidy (apps/chute_sim.cpp and
# the headers it includes: the numerics, the scenario files, HDF5), ruff (the Python of the package,
# the tests, the benchmarks and the docs) and mypy (the public API). Prints each tool's findings and
# count; fails if any tool finds something.
# Usage: bash scripts/lint.sh          (after scripts/setup.sh --test, which installs the tools)
#        bash scripts/lint.sh --fix    applies clang-format and ruff's safe fixes instead of checking them
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
case "${1:-}" in
  "") ;;
  --fix) fix=1 ;;
  *) echo "lint.sh: unknown option '$1': allowed none (check) or --fix" >&2; exit 2 ;;
esac
start=$SECONDS
failed=()

mapfile -t cxx < <(git ls-files '*.hpp' '*.cpp' '*.h' '*.cc')
echo "== clang-format (${#cxx[@]} files)"
if [ "$fix" -eq 1 ]; then
  clang-format-14 -i "${cxx[@]}"
else
  changed=0
  for f in "${cxx[@]}"; do
    n=$(clang-format-14 "$f" | diff "$f" - | grep -c '^<' || true)
    if [ "$n" -gt 0 ]; then echo "  $f: $n lines to reformat"; changed=$((changed + n)); fi
  done
  echo "clang-format: $changed lines to reformat (bash scripts/lint.sh --fix)"
  [ "$changed" -eq 0 ] || failed+=(clang-format)
fi

echo "== clang-tidy (apps/chute_sim.cpp and the chute headers it includes)"
cmake -S . -B build/lint -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DCHUTE_BUILD_TESTS=OFF \
  -DCHUTE_BUILD_PYTHON=OFF >/dev/null
cmake --build build/lint --target chute_revision >/dev/null
tidy=$(clang-tidy-14 -p build/lint --quiet apps/chute_sim.cpp 2>/dev/null | grep -E '^/.*: (warning|error):' || true)
[ -z "$tidy" ] || echo "$tidy"
count=$(printf '%s' "$tidy" | grep -c . || true)
echo "clang-tidy: $count findings"
[ "$count" -eq 0 ] || failed+=(clang-tidy)

echo "== ruff"
if [ "$fix" -eq 1 ]; then
  .venv/bin/ruff check --fix . || failed+=(ruff)
else
  .venv/bin/ruff check --output-format concise . || failed+=(ruff)
fi

echo "== mypy (the public API)"
.venv/bin/mypy || failed+=(mypy)

if [ "${#failed[@]}" -gt 0 ]; then
  echo "lint: failed (${failed[*]}) in $((SECONDS - start)) s" >&2
  exit 1
fi
echo "lint: passed in $((SECONDS - start)) s"
