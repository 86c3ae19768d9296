#!/usr/bin/env bash
# Installs everything chute needs on Debian: the compilers and C++ libraries from apt (Clang 14 and its
# runtime libraries for the fuzzer of scripts/check_code.sh), then the Python package (with chute_sim)
# into the virtual environment .venv, built from this checkout.
# Usage: bash scripts/setup.sh            (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config git \
  libeigen3-dev libhdf5-dev libtomlplusplus-dev libcli11-dev libgtest-dev \
  clang-14 libclang-rt-14-dev \
  python3 python3-dev python3-venv python3-pip >/dev/null

# The packages the interpreter already has (numpy, matplotlib, ...) are reused.
[ -x .venv/bin/python ] || python3 -m venv --system-site-packages .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet ".[test]"
echo "chute $(.venv/bin/python -c 'import chute; print(chute.__version__)') installed in .venv"
