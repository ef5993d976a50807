// 1000 closed-loop runs of the quadrotor reference plan (248 steps, hover loop at step 247):
// wall time with 1 and 2 threads, and the two satisfaction fractions as counters.
// Figures and their reading: docs/simulate.md.
#include <benchmark/benchmark.h>

#include "idprtl/plan.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"

namespace {

const std::string kDir = IDPRTL_SOURCE_DIR;

void BM_SimulateQuadrotor1000Runs(benchmark::State& state) {
  idprtl::Problem pb = idprtl::LoadSpec(kDir + "/specs/quadrotor_inspection_both.yaml");
  idprtl::Plan plan =
      *idprtl::ReadPlanFile(kDir + "/specs/plans/quadrotor_inspection_both.json").plan;
  idprtl::SimulateOptions opt;
  opt.runs = 1000;
  opt.threads = static_cast<int>(state.range(0));
  opt.state_weight = static_cast<double>(state.range(1));
  idprtl::SimulationResult r;
  for (auto _ : state) {
    r = idprtl::Simulate(pb, plan, opt);
    benchmark::DoNotOptimize(r.on_true.successes);
  }
  state.counters["belief_fraction"] = r.on_belief.fraction();
  state.counters["true_fraction"] = r.on_true.fraction();
  state.counters["projected_inputs"] = r.projected_inputs.fraction();
  state.counters["worst_literal_fraction"] = r.worst.empty() ? 1.0 : r.worst[0].on_true.fraction();
}
// Arguments: threads, LQR state weight (Q = w I, R = I).
BENCHMARK(BM_SimulateQuadrotor1000Runs)
    ->ArgNames({"threads", "state_weight"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({2, 100})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
