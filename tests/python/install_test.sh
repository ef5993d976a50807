#!/usr/bin/env bash
# `cmake --install` into a temporary prefix puts a working `idprtl` package where the interpreter
# looks for that prefix: it imports from there (not from the build tree) and solves a spec.
set -euo pipefail
build_dir=$1; source_dir=$2; python=$3; site=$4
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
test -f "$tmp/prefix/$site/idprtl/__init__.py"
cd "$tmp"
PYTHONPATH="$tmp/prefix/$site" "$python" - "$tmp/prefix" "$source_dir/specs/examples/reach_avoid.yaml" <<'PY'
import sys, idprtl
assert idprtl.__file__.startswith(sys.argv[1]), idprtl.__file__
p = idprtl.load_spec(sys.argv[2])
r = idprtl.solve(p, seed=0)
assert r.status == "feasible" and idprtl.verify(p, r.plan)[0], r
print("installed idprtl", idprtl.__version__, "at", idprtl.__file__, ":", r)
PY
