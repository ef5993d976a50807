// The unbounded emptiness check (emptiness.h) with and without the covariance bound indexed by
// the step (EmptinessOptions::index_by_step), and with state-dependent noise.
//
//   VisitInOrder/r/index   visit r unit boxes in order, then F G home (as bmc_benchmark):
//                          feasible, the check's cost on a problem the index cannot help
//                          (index = 0: off, 1: on, the default)
//   CertainStart/far|near/index   variance 1e-8 at the start, a 0.18-wide target only steps
//                          1-3 are certain enough for, 7 (far) or 1.5 (near) away: far is
//                          empty only with the index
//   StateDependentTightTarget      sensing variance 0.25 + 0.1 (px - 2.5)^2 (>= 0.25): empty
//                          by the interval bound W_min
//
// Counters: empty (1 if the check proved emptiness), nonempty (1 if it found a run).
#include <benchmark/benchmark.h>

#include <cmath>
#include <sstream>
#include <string>

#include "idprtl/emptiness.h"
#include "idprtl/spec.h"

namespace idprtl {
namespace {

std::string Integrator2d(double w, double h, double x0, double y0, const std::string& noise,
                         const std::string& predicates, const std::string& formula, const std::string& cov,
                         const std::string& cov0) {
  std::ostringstream s;
  s.precision(17);
  s << "name: t\nsystem:\n  states: [px, py]\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
    << "  disturbance: {diagonal: [" << cov << ", " << cov << "]}\n  noise: {diagonal: [" << noise << ", " << noise
    << "]}\n  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0], upper: [" << w << ", " << h << "]}\n"
    << "initial:\n  mean: [" << x0 << ", " << y0 << "]\n  covariance: {diagonal: [" << cov0 << ", " << cov0
    << "]}\npredicates:\n" << predicates << "formula: \"" << formula << "\"\n";
  return s.str();
}

std::string VisitInOrderSpec(int r) {
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(r))));
  const double size = 3.0 * cols + 2.0;
  std::ostringstream p;
  p << "  home: {box: {px: [0, 1], py: [0, 1]}}\n";
  for (int i = 0; i < r; ++i) {
    const double x = 3.0 * (i % cols) + 2.0, y = 3.0 * (i / cols) + 2.0;
    p << "  b" << i + 1 << ": {box: {px: [" << x << ", " << x + 1 << "], py: [" << y << ", " << y + 1 << "]}}\n";
  }
  std::string formula = "F G home";
  for (int i = r; i >= 1; --i) formula = "F(b" + std::to_string(i) + " & " + formula + ")";
  return Integrator2d(size, size, 0.5, 0.5, "0.01", p.str(), formula, "0.0001", "0.0001");
}

std::string CertainStartSpec(double target_x) {
  std::ostringstream p;
  p.precision(17);
  p << "  target: {box: {px: [" << target_x - 0.09 << ", " << target_x + 0.09 << "], py: [1.91, 2.09]}}\n";
  return Integrator2d(12, 4, 1, 2, "0.1", p.str(), "F target", "0.001", "1.0e-8");
}

void Time(benchmark::State& state, const std::string& spec, bool index) {
  const Problem pb = ParseSpec(spec, "bench.yaml");
  EmptinessOptions opt;
  opt.index_by_step = index;
  EmptinessResult r;
  for (auto _ : state) {
    r = CheckEmptiness(pb, opt);
    benchmark::DoNotOptimize(r.status);
  }
  state.counters["empty"] = r.status == EmptinessResult::Status::kEmpty;
  state.counters["nonempty"] = r.status == EmptinessResult::Status::kNonEmpty;
}

void BM_VisitInOrder(benchmark::State& state) {
  Time(state, VisitInOrderSpec(static_cast<int>(state.range(0))), state.range(1) != 0);
}
BENCHMARK(BM_VisitInOrder)->ArgsProduct({{8, 16, 32}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_CertainStart(benchmark::State& state, double x) { Time(state, CertainStartSpec(x), state.range(0) != 0); }
BENCHMARK_CAPTURE(BM_CertainStart, far, 8.0)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CertainStart, near, 2.5)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_StateDependentTightTarget(benchmark::State& state) {
  Time(state,
       Integrator2d(5, 5, 1, 1, "\"0.25 + 0.1*(px-2.5)^2\"", "  target: {box: {px: [3, 3.2], py: [3, 3.2]}}\n",
                    "F target", "0.0001", "1"),
       true);
}
BENCHMARK(BM_StateDependentTightTarget)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace idprtl

BENCHMARK_MAIN();
