#!/usr/bin/env bash
# Peer comparison against OMPL (docs/benchmarks.md): installs Debian's OMPL if missing,
# configures and builds this separate CMake project, and runs the comparison.
#
#   benchmarks/peers/ompl/run.sh [peer_comparison flags, e.g. --seeds 20 --time-limit 10]
#
# Environment: BUILD_DIR (default build-ompl), OUT_DIR (default $BUILD_DIR/results),
# JOBS (default 2). The CSV of every run and the Markdown summary land in OUT_DIR.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-ompl}"
OUT_DIR="${OUT_DIR:-$BUILD_DIR/results}"
JOBS="${JOBS:-2}"

if ! dpkg-query -W -f='${Status}' libompl-dev 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y libompl-dev
fi

cmake -S "$ROOT/benchmarks/peers/ompl" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j"$JOBS" --target peer_comparison deterministic_task_test
# The independent plan check must reject what it should before it judges anyone's plans.
"$BUILD_DIR/deterministic_task_test" > /dev/null

mkdir -p "$OUT_DIR"
# One process, single-threaded planners on both sides: at most one core.
"$BUILD_DIR/peer_comparison" --csv "$OUT_DIR/peer_comparison.csv" \
  --markdown "$OUT_DIR/peer_comparison.md" "$@"
