#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
#
# Set-up, build and the README's two commands.
#
#   ./setup.sh          install every dependency (Debian/Ubuntu packages, then a Python venv in .venv)
#   ./setup.sh demo     dependencies + Release build + the main experiment, with its summary
#   ./setup.sh test     dependencies + Release build + every C++ test (ctest) and Python test (pytest)
#   ./setup.sh asan     dependencies + ASan/UBSan build + the C++ tests
#   ./setup.sh tsan     dependencies + ThreadSanitizer build of the library and the thread tests, run
#   ./setup.sh fuzz [s] system packages + clang and libFuzzer + the `fuzz` preset, then each fuzz
#                       harness for s seconds (default 600) through tests/fuzz/run.sh
#
# Idempotent: installed packages, the venv and the build trees are reused.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
JOBS="${LARA_JOBS:-$(nproc 2>/dev/null || echo 2)}"

APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libnanoflann-dev libbox2d-dev catch2 libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  python3 python3-dev python3-venv python3-pip
)
# pybind11 and pybind11-stubgen are pinned: python/lara/_core.pyi is their output, compared in a test.
PY_PACKAGES=("scikit-build-core>=0.10" "pybind11==3.1.0" "pybind11-stubgen==2.5.5" "numpy>=1.22" "pytest>=7"
             "gymnasium>=1.0" "matplotlib>=3.5" "pandas>=1.5" "scipy>=1.9" "statsmodels>=0.14"
             "pyDOE3>=1.0" "ray>=2.9" "pyarrow>=12"   # sweeps: designs, the Ray backend, Parquet export
             "pykdtree>=1.3")  # bench/bench_python.py's baseline (with scipy)

# Only `./setup.sh fuzz` needs these (clang 14 and its compiler-rt, which holds libFuzzer).
FUZZ_APT_PACKAGES=(clang libclang-rt-14-dev)

say() { printf '[setup] %s\n' "$*"; }

install_system_packages() {  # install_system_packages [package...]; default APT_PACKAGES
  local wanted=("$@")
  if ((${#wanted[@]} == 0)); then wanted=("${APT_PACKAGES[@]}"); fi
  local id="" like=""
  if [[ -r /etc/os-release ]]; then
    id="$(. /etc/os-release && echo "${ID:-}")"
    like="$(. /etc/os-release && echo "${ID_LIKE:-}")"
  fi
  if [[ "$id" != debian && "$id" != ubuntu && "$like" != *debian* && "$like" != *ubuntu* ]]; then
    say "this script installs packages on Debian or Ubuntu only (found '${id:-unknown}')."
    say "install these (or your system's equivalents) by hand, then run it again with LARA_SKIP_APT=1:"
    say "  ${wanted[*]}"
    exit 1
  fi
  local missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then
    say "system packages: all present"
    return
  fi
  local sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  say "installing system packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_python_packages() {
  if [[ ! -x "$VENV/bin/python" ]]; then
    say "creating the Python environment $VENV"
    python3 -m venv "$VENV"
  fi
  # pip leaves satisfied requirements alone (and does not go to the index for them).
  say "Python packages in $VENV: ${PY_PACKAGES[*]}"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check "${PY_PACKAGES[@]}"
}

deps() {
  if [[ "${LARA_SKIP_APT:-0}" != 1 ]]; then install_system_packages; fi
  install_python_packages
}

build() {  # build <preset>
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1" -j "$JOBS"
}

python_install() {
  say "building and installing the Python package (pip install .)"
  "$VENV/bin/python" -m pip install -q --no-build-isolation "$ROOT"
}

cmd="${1:-deps}"
case "$cmd" in
  deps)
    deps
    ;;
  demo)
    deps
    build release
    say "main job: SARSA(lambda) + skewed CMAC on the double integrator (experiments/double-integrator-cmac-skewed.toml)"
    "$ROOT/build/release/apps/lara" run "$ROOT/experiments/double-integrator-cmac-skewed.toml"
    ;;
  test)
    deps
    build release
    ctest --preset release
    python_install
    LARA_CLI="$ROOT/build/release/apps/lara" "$VENV/bin/python" -m pytest
    ;;
  asan)
    deps
    build asan
    ctest --preset asan
    ;;
  tsan)
    # Only the library and tests/threads are built (LARA_TEST_AREAS in the preset), and only the
    # tests labelled "threads" run; any report fails the run (halt_on_error).
    deps
    build tsan
    ctest --preset tsan
    ;;
  fuzz)  # C++ only: no Python environment
    if [[ "${LARA_SKIP_APT:-0}" != 1 ]]; then
      install_system_packages
      install_system_packages "${FUZZ_APT_PACKAGES[@]}"
    fi
    build fuzz
    ctest --preset fuzz  # the committed corpus replays cleanly before anything new is tried
    "$ROOT/tests/fuzz/run.sh" "${2:-600}"
    ;;
  *)
    echo "usage: ./setup.sh [deps|demo|test|asan|tsan|fuzz [seconds]]" >&2
    exit 2
    ;;
esac
