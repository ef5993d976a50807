#!/usr/bin/env bash
# Installs the Debian 12 packages idprtl needs to build and test, and only those that are
# missing. Safe to run again: it checks first, and does nothing when everything is there.
#   scripts/install-deps.sh            build + test dependencies
#   scripts/install-deps.sh --fuzz     also clang and its runtime libraries (libFuzzer, the
#                                      sanitizers: libclang-rt-dev, only recommended by clang,
#                                      which --no-install-recommends leaves out) for the
#                                      libFuzzer targets; .ci/run passes it
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libz3-dev libyaml-cpp-dev libmuparser-dev libboost-dev
  nlohmann-json3-dev libcli11-dev libnanoflann-dev libglpk-dev coinor-libclp-dev coinor-libcbc-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 librsvg2-bin
  pybind11-dev python3-dev python3-numpy python3-matplotlib python3-distributed python3-pytest
  python3-venv python3-setuptools python3-wheel python3-build python3-pandas
  python3-nbclient python3-nbformat python3-ipykernel
)
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=(clang libclang-rt-dev) ;;
    *) echo "install-deps.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps.sh: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps.sh: done"
