// Belief step (n = 6, p = 3, state-dependent noise: the quadrotor) and atom evaluation.
#include <benchmark/benchmark.h>

#include "idprtl/belief.h"
#include "idprtl/spec.h"

namespace {

idprtl::Problem Quadrotor() {
  return idprtl::LoadSpec(std::string(IDPRTL_SOURCE_DIR) + "/specs/quadrotor_inspection.yaml");
}

void BM_BeliefStepQuadrotor(benchmark::State& state) {
  idprtl::Problem pb = Quadrotor();
  idprtl::BeliefDynamics dyn(pb);
  idprtl::Belief b = pb.initial, next;
  Eigen::VectorXd u(3);
  u << 0.1, -0.2, 0.05;
  for (auto _ : state) {
    dyn.Step(b, u, &next);
    benchmark::DoNotOptimize(next.covariance.data());
    b.covariance = next.covariance;  // keep the mean fixed, the covariance evolving
  }
}
BENCHMARK(BM_BeliefStepQuadrotor);

void BM_CovarianceStepQuadrotor(benchmark::State& state) {
  idprtl::Problem pb = Quadrotor();
  idprtl::BeliefDynamics dyn(pb);
  Eigen::MatrixXd S = pb.initial.covariance, out;
  Eigen::VectorXd m = pb.initial.mean;
  for (auto _ : state) {
    dyn.CovarianceStep(S, m, &out);
    benchmark::DoNotOptimize(out.data());
    S.swap(out);
  }
}
BENCHMARK(BM_CovarianceStepQuadrotor);

void BM_AtomMargin(benchmark::State& state) {
  idprtl::Problem pb = Quadrotor();
  const idprtl::Belief& b = pb.initial;
  size_t i = 0;
  for (auto _ : state) {
    const idprtl::Atom& a = pb.atoms[i++ % pb.atoms.size()];
    benchmark::DoNotOptimize(idprtl::LiteralMargin(a, false, b.mean, b.covariance));
  }
}
BENCHMARK(BM_AtomMargin);

void BM_NoiseEvaluation(benchmark::State& state) {
  idprtl::Problem pb = Quadrotor();
  Eigen::MatrixXd W;
  Eigen::VectorXd x = pb.initial.mean;
  for (auto _ : state) {
    pb.system.noise.Evaluate(x, &W);
    benchmark::DoNotOptimize(W.data());
  }
}
BENCHMARK(BM_NoiseEvaluation);

}  // namespace

BENCHMARK_MAIN();
