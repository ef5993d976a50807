// The discrete layer: time to the first abstract path, and to "exhausted up to K".
//
//   Quadrotor/FirstPath        specs/quadrotor_inspection.yaml, default options
//   QuadrotorShortestFirstPath the same with Options::shortest
//   QuadrotorFivePaths         FirstPaths(5): each path blocked as an exact lasso
//   VisitInOrder/FirstPath/r   2-D single integrator, r unit boxes on a grid, the formula
//                              F(b1 & F(b2 & ... F(br & F G home))), default options
//                              (initial bound 2, growth 2)
//   VisitInOrder/FirstPathAtKnownBound/r   the same with initial bound = the bound needed
//   VisitInOrder/ExhaustedBelowBound/r     max bound = the needed bound - 1, one check
//   FirstPath/<spec>_explicit, _z3   the first path of an example spec with the explicit
//                              search (the default, Options::explicit_first_path) and with Z3
//                              from the first call
//
// Counters: bound (of the answer), checks, z3_s (seconds inside Z3), cells (of the path),
// explicit (1 if the explicit search gave the answer), explicit_s (seconds it took).
#include <benchmark/benchmark.h>

#include <cmath>
#include <sstream>
#include <string>

#include "idprtl/bmc.h"
#include "idprtl/spec.h"

namespace idprtl {
namespace {

std::string VisitInOrderSpec(int r) {
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(r))));
  const double size = 3.0 * cols + 2.0;
  std::ostringstream s;
  s << "name: visit-" << r << "\n"
    << "system:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
    << "  disturbance: {diagonal: [0.0001, 0.0001]}\n  noise: {diagonal: [0.01, 0.01]}\n"
    << "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0], upper: [" << size << ", " << size << "]}\n"
    << "initial:\n  mean: [0.5, 0.5]\n  covariance: {diagonal: [0.0001, 0.0001]}\n"
    << "predicates:\n  home: {box: {x0: [0, 1], x1: [0, 1]}}\n";
  for (int i = 0; i < r; ++i) {
    const double x = 3.0 * (i % cols) + 2.0, y = 3.0 * (i / cols) + 2.0;
    s << "  b" << i + 1 << ": {box: {x0: [" << x << ", " << x + 1 << "], x1: [" << y << ", "
      << y + 1 << "]}}\n";
  }
  std::string formula = "F G home";
  for (int i = r; i >= 1; --i) formula = "F(b" + std::to_string(i) + " & " + formula + ")";
  s << "formula: \"" << formula << "\"\n";
  return s.str();
}

void Report(benchmark::State& state, const DiscretePlanner::Result& r) {
  state.counters["bound"] = r.bound;
  state.counters["checks"] = r.statistics.checks;
  state.counters["z3_s"] = r.statistics.z3_seconds;
  state.counters["cells"] = r.path ? r.path->size() : 0;
  state.counters["explicit"] = r.has_path() && r.statistics.checks == 0 ? 1 : 0;
  state.counters["explicit_s"] = r.statistics.explicit_seconds;
}

// A fresh planner and its first path per iteration; the path must exist.
void TimeFirstPath(benchmark::State& state, const std::string& spec,
                   const DiscretePlanner::Options& options) {
  const Problem p = LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/" + spec);
  DiscretePlanner::Result last;
  for (auto _ : state) {
    DiscretePlanner planner(p, options);
    last = planner.Next();
    if (!last.has_path()) state.SkipWithError(last.message.c_str());
  }
  Report(state, last);
}

void BM_QuadrotorFirstPath(benchmark::State& state) {
  TimeFirstPath(state, "specs/quadrotor_inspection.yaml", DiscretePlanner::Options());
}
BENCHMARK(BM_QuadrotorFirstPath)->Unit(benchmark::kMillisecond);

void BM_QuadrotorShortestFirstPath(benchmark::State& state) {
  DiscretePlanner::Options o;
  o.shortest = true;
  TimeFirstPath(state, "specs/quadrotor_inspection.yaml", o);
}
BENCHMARK(BM_QuadrotorShortestFirstPath)->Unit(benchmark::kMillisecond);

void BM_QuadrotorFivePaths(benchmark::State& state) {
  const Problem p = LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/specs/quadrotor_inspection.yaml");
  for (auto _ : state) {
    PathListing listing = FirstPaths(p, 5, DiscretePlanner::Options());
    if (listing.paths.size() != 5) state.SkipWithError("fewer than 5 paths");
  }
}
BENCHMARK(BM_QuadrotorFivePaths)->Unit(benchmark::kMillisecond);

// The bound the visit-in-order family needs: home, then {} and b_i for each box, then {} and
// home with its self loop: 2r + 3 positions of a lasso.
int NeededBound(int r) { return 2 * r + 3; }

void BM_VisitInOrder(benchmark::State& state, int mode) {
  const int r = static_cast<int>(state.range(0));
  const Problem p = ParseSpec(VisitInOrderSpec(r), "visit.yaml");
  DiscretePlanner::Options o;
  o.max_bound = 4 * r + 8;
  o.time_budget_seconds = 120;
  if (mode == 1) o.initial_bound = NeededBound(r);
  if (mode == 2) o.initial_bound = o.max_bound = NeededBound(r) - 1;
  DiscretePlanner::Result last;
  for (auto _ : state) {
    DiscretePlanner planner(p, o);
    last = planner.Next();
    const DiscretePlanner::Status expected =
        mode == 2 ? DiscretePlanner::Status::kExhausted : DiscretePlanner::Status::kPath;
    if (last.status != expected) state.SkipWithError(last.message.c_str());
  }
  Report(state, last);
}
// r = 2, 4, ..., 32 boxes, in milliseconds.
void VisitInOrderSizes(benchmark::internal::Benchmark* b) {
  for (int r : {2, 4, 8, 16, 32}) b->Arg(r);
  b->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_VisitInOrder, FirstPath, 0)->Apply(VisitInOrderSizes);
BENCHMARK_CAPTURE(BM_VisitInOrder, FirstPathAtKnownBound, 1)->Apply(VisitInOrderSizes);
BENCHMARK_CAPTURE(BM_VisitInOrder, ExhaustedBelowBound, 2)->Apply(VisitInOrderSizes);

void BM_FirstPath(benchmark::State& state, const char* spec, bool explicit_first) {
  DiscretePlanner::Options o;
  o.explicit_first_path = explicit_first;
  TimeFirstPath(state, spec, o);
}
#define IDPRTL_FIRST_PATH(name, spec)                                              \
  BENCHMARK_CAPTURE(BM_FirstPath, name##_explicit, spec, true)->Unit(benchmark::kMillisecond); \
  BENCHMARK_CAPTURE(BM_FirstPath, name##_z3, spec, false)->Unit(benchmark::kMillisecond)
IDPRTL_FIRST_PATH(reach_avoid, "specs/examples/reach_avoid.yaml");
IDPRTL_FIRST_PATH(narrow_passage, "specs/examples/narrow_passage.yaml");
IDPRTL_FIRST_PATH(stepping_stones, "specs/examples/stepping_stones.yaml");
IDPRTL_FIRST_PATH(either_or, "specs/examples/either_or.yaml");
IDPRTL_FIRST_PATH(door_puzzle, "specs/examples/door_puzzle.yaml");
IDPRTL_FIRST_PATH(multi_target, "specs/examples/multi_target.yaml");
IDPRTL_FIRST_PATH(quadrotor, "specs/quadrotor_inspection.yaml");
#undef IDPRTL_FIRST_PATH

}  // namespace
}  // namespace idprtl

BENCHMARK_MAIN();
