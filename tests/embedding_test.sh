#!/usr/bin/env bash
# Installs the built project into a temporary prefix, builds docs/embedding against the
# installed package with find_package(idprtl), and runs it on a small example.
set -euo pipefail
# A third argument, if given, is passed as compiler and linker flags (the sanitizer build
# passes -fsanitize=...: an instrumented library needs an instrumented program).
build_dir=$1; source_dir=$2; flags=${3:-}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
cmake -S "$source_dir/docs/embedding" -B "$tmp/embed" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$tmp/embed" >/dev/null
LD_LIBRARY_PATH="$tmp/prefix/lib:${LD_LIBRARY_PATH:-}" "$tmp/embed/solve_spec" "$source_dir/specs/examples/reach_avoid.yaml"
