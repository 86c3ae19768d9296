#!/usr/bin/env bash
# Installs chute on Debian, from this checkout, into the virtual environment .venv (with chute_sim).
#   bash scripts/setup.sh           the user set-up: the compilers and C++ libraries chute builds with
#                                   (apt), then the Python package and its run-time dependencies
#   bash scripts/setup.sh --test    the test set-up: the same, plus GoogleTest (the C++ tests), Clang 14
#                                   and its runtime libraries (the fuzzer and sanitizers of
#                                   scripts/check_code.sh), clang-format, clang-tidy (scripts/lint.sh),
#                                   ccache (scripts/test.sh), and the extras test, docs and lint
#                                   (pytest, Sphinx, ruff, mypy)
# Run as root, or with sudo available. scripts/benchmark.sh runs the first, scripts/test.sh the second.
set -euo pipefail
cd "$(dirname "$0")/.."

user_packages=(build-essential cmake pkg-config git libeigen3-dev libhdf5-dev libtomlplusplus-dev libcli11-dev
               python3 python3-dev python3-venv python3-pip)
test_packages=(libgtest-dev clang-14 libclang-rt-14-dev clang-format-14 clang-tidy-14 ccache)
case "${1:-}" in
  "") packages=("${user_packages[@]}"); target="." ;;
  --test) packages=("${user_packages[@]}" "${test_packages[@]}"); target=".[test,docs,lint]" ;;
  *) echo "setup.sh: unknown option '$1': allowed none (the user set-up) or --test" >&2; exit 2 ;;
esac

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null

# Where ccache is installed (the test set-up), the package's C++ compiles through it too.
if command -v ccache >/dev/null; then export CMAKE_CXX_COMPILER_LAUNCHER=ccache; fi
# The packages the interpreter already has (numpy, matplotlib, ...) are reused.
[ -x .venv/bin/python ] || python3 -m venv --system-site-packages .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "$target"
echo "chute $(.venv/bin/python -c 'import chute; print(chute.__version__)') installed in .venv ($target)"
