#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/, clang++) in build-fuzz and runs each for a short,
# fixed time from the checked-in corpus (and, for fuzz_spec, every spec under specs/). A crash,
# a sanitizer report, a leak, an out-of-memory or an input slower than 10 s fails the script.
#   scripts/fuzz-smoke.sh               60 s per target
#   IDPRTL_FUZZ_SECONDS=600 scripts/fuzz-smoke.sh
# New inputs go to build-fuzz/smoke-corpus/ (the checked-in corpus is read only); a failing
# input is left as build-fuzz/smoke-artifacts/<target>-crash-*. Longer campaigns:
# docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${IDPRTL_FUZZ_SECONDS:-60}
build=${IDPRTL_FUZZ_BUILD_DIR:-build-fuzz}

CXX=clang++ cmake -S . -B "$build" -DIDPRTL_FUZZ=ON -DIDPRTL_BUILD_TESTS=ON \
  -DIDPRTL_BUILD_BENCHMARKS=OFF -DIDPRTL_BUILD_PYTHON=OFF >/dev/null
nice -n 10 cmake --build "$build" -j2 --target fuzz_spec fuzz_formula fuzz_plan

fuzz="$root/tests/fuzz"
declare -A seeds=(
  [fuzz_spec]="$fuzz/corpus/spec $root/specs"
  [fuzz_formula]="$fuzz/corpus/formula"
  [fuzz_plan]="$fuzz/corpus/plan"
)
declare -A dicts=([fuzz_spec]=spec.dict [fuzz_formula]=formula.dict [fuzz_plan]=plan.dict)

status=0
for target in fuzz_spec fuzz_formula fuzz_plan; do
  work="$build/smoke-corpus/$target"
  artifacts="$build/smoke-artifacts"
  rm -rf "$work" && mkdir -p "$work" "$artifacts"
  log="$build/smoke-$target.log"
  # shellcheck disable=SC2086  # the seed directories are split on purpose
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
      "$build/bin/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -dict="$fuzz/${dicts[$target]}" -print_final_stats=1 \
      -artifact_prefix="$artifacts/$target-" "$work" ${seeds[$target]} >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
    grep -E 'ERROR|SUMMARY|==[0-9]+==|Test unit written' "$log" | head -20 || true
  fi
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 | tr -s '\t ' ' ' || true)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  echo "fuzz-smoke: $target ${seconds}s: ${runs:-?} runs; ${done_line:-no DONE line}; $result"
done
exit $status
