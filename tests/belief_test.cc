// Belief dynamics (MLO Kalman step) and chance atoms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "idprtl/belief.h"
#include "idprtl/error.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SourcePath;
using testing::SpecFromText;

const char* kScalarSpec = R"(
name: scalar
system:
  A: [[1.0]]
  B: [[0.5]]
  C: [[2.0]]
  disturbance: [[0.1]]
  noise: [[0.4]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [1.0], covariance: [[0.3]]}
predicates:
  low: {h: [1], a: 2.0}
formula: "G low"
)";

TEST(BeliefDynamics, ScalarKalmanStepMatchesHandComputation) {
  Problem pb = SpecFromText(kScalarSpec);
  BeliefDynamics dyn(pb);
  Belief b = dyn.Step(pb.initial, Eigen::VectorXd::Constant(1, 0.4));
  // m' = 1 + 0.5 * 0.4 = 1.2;  G = 0.3 + 0.1 = 0.4;  K = G C / (C G C + W) = 0.8 / 2.0 = 0.4;
  // S' = G - K C G = 0.4 - 0.4 * 2 * 0.4 = 0.08.
  EXPECT_NEAR(b.mean(0), 1.2, 1e-15);
  EXPECT_NEAR(b.covariance(0, 0), 0.08, 1e-15);
}

TEST(BeliefDynamics, TwoDimensionalStepMatchesTextbookForm) {
  Problem pb = SpecFromText(R"(
name: twod
system:
  A: [[1, 0.1], [0, 1]]
  B: [[0.005], [0.1]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.001, 0.01]}
  noise: [[0.05]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial: {mean: [0.5, -0.2], covariance: [[0.2, 0.05], [0.05, 0.1]]}
predicates:
  p: {h: [1, 0], a: 2.0}
formula: "F p"
)");
  BeliefDynamics dyn(pb);
  Eigen::VectorXd u(1);
  u << 0.3;
  Belief b = dyn.Step(pb.initial, u);
  const auto& s = pb.system;
  Eigen::MatrixXd G = s.A * pb.initial.covariance * s.A.transpose() + s.disturbance;
  Eigen::MatrixXd W = s.noise.Evaluate(b.mean);
  Eigen::MatrixXd K = G * s.C.transpose() * (s.C * G * s.C.transpose() + W).inverse();
  Eigen::MatrixXd S = G - K * s.C * G;
  EXPECT_LT((b.covariance - S).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((b.mean - (s.A * pb.initial.mean + s.B * u)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(BeliefDynamics, NoiseIsEvaluatedAtThePredictedMean) {
  // W(x) = x^2 + 0.01: with m = 1 and u moving the mean to 3, W must be 9.01, not 1.01.
  Problem pb = SpecFromText(R"(
name: predicted
system:
  states: [x]
  A: [[1.0]]
  B: [[1.0]]
  C: [[1.0]]
  disturbance: [[0.0]]
  noise: {diagonal: ["x^2 + 0.01"]}
  input_bounds: {lower: [-5], upper: [5]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [1.0], covariance: [[1.0]]}
predicates:
  p: {h: [1], a: 2.0}
formula: "F p"
)");
  BeliefDynamics dyn(pb);
  Belief b = dyn.Step(pb.initial, Eigen::VectorXd::Constant(1, 2.0));
  EXPECT_NEAR(b.covariance(0, 0), 1.0 * 9.01 / (1.0 + 9.01), 1e-14);
}

TEST(BeliefDynamics, CovarianceStaysSymmetricPositiveDefiniteOverTenThousandSteps) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  BeliefDynamics dyn(pb);
  Belief b = pb.initial;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> du(-1.0, 1.0);
  for (int k = 0; k < 10000; ++k) {
    Eigen::VectorXd u(3);
    u << du(rng), du(rng), du(rng);
    // Keep the mean inside a bounded region so it sweeps both the GPS and the camera zone.
    b.mean.head(3) = b.mean.head(3).cwiseMax(0.0).cwiseMin(10.0);
    b.mean.tail(3) = b.mean.tail(3).cwiseMax(-2.0).cwiseMin(2.0);
    dyn.Step(b, u, &b);
    ASSERT_EQ((b.covariance - b.covariance.transpose()).cwiseAbs().maxCoeff(), 0.0) << "step " << k;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(b.covariance);
    ASSERT_GT(es.eigenvalues().minCoeff(), 0.0) << "step " << k;
    ASSERT_TRUE(b.covariance.allFinite());
  }
}

// Constant noise: CovarianceStep remembers results by the bits of S. The same noise written
// as expressions takes the uncached path; both must give bit-identical beliefs, for
// covariances that repeat (a tree grown from one root), for more distinct covariances than
// the cache holds, and when the output aliases the input.
TEST(BeliefDynamics, CachedCovarianceStepIsBitIdenticalToTheComputedOne) {
  Problem pb = LoadSpec(SourcePath("specs/examples/reach_avoid.yaml"));
  ASSERT_FALSE(pb.system.noise.state_dependent());
  LinearSystem uncached_system = pb.system;
  const Eigen::MatrixXd W = pb.system.noise.Evaluate(pb.initial.mean);
  std::vector<std::string> expressions;
  for (int i = 0; i < W.rows(); ++i) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", W(i, i));
    expressions.push_back(text);
  }
  uncached_system.noise = NoiseModel(expressions, pb.system.state_names, "test", "noise");
  ASSERT_TRUE(uncached_system.noise.state_dependent());
  const BeliefDynamics cached(pb);
  const BeliefDynamics computed(uncached_system);

  auto same_bits = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> du(-1.0, 1.0);
  std::uniform_int_distribution<int> restart(0, 40);
  // Repeating covariances: random walks that restart at the initial belief.
  Belief a = pb.initial, b = pb.initial;
  for (int k = 0; k < 3000; ++k) {
    if (restart(rng) == 0) a = b = pb.initial;
    Eigen::VectorXd u(2);
    u << du(rng), du(rng);
    Belief next_a, next_b;
    cached.Step(a, u, &next_a);
    computed.Step(b, u, &next_b);
    ASSERT_TRUE(same_bits(next_a.covariance, next_b.covariance)) << "step " << k;
    ASSERT_TRUE(same_bits(next_a.mean, next_b.mean)) << "step " << k;
    // Aliased output.
    cached.Step(a, u, &a);
    ASSERT_TRUE(same_bits(a.covariance, next_a.covariance)) << "step " << k;
    b = next_b;
  }
  // More distinct covariances than the cache holds, each asked twice in a row.
  for (std::size_t k = 0; k < BeliefDynamics::kCovarianceCacheEntries + 500; ++k) {
    Eigen::MatrixXd L = Eigen::MatrixXd::Random(4, 4);
    const Eigen::MatrixXd S = L * L.transpose() + 1e-3 * Eigen::MatrixXd::Identity(4, 4);
    Eigen::MatrixXd from_cache, from_computation;
    cached.CovarianceStep(S, pb.initial.mean, &from_cache);
    computed.CovarianceStep(S, pb.initial.mean, &from_computation);
    ASSERT_TRUE(same_bits(from_cache, from_computation)) << "covariance " << k;
    cached.CovarianceStep(S, pb.initial.mean, &from_cache);
    ASSERT_TRUE(same_bits(from_cache, from_computation)) << "covariance " << k << ", again";
  }
}

TEST(BeliefDynamics, CovarianceCacheIsBoundedInBytesForLargeSystems) {
  Problem small = LoadSpec(SourcePath("specs/examples/reach_avoid.yaml"));
  EXPECT_EQ(BeliefDynamics(small).covariance_cache_capacity(),
            BeliefDynamics::kCovarianceCacheEntries);
  Problem active = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  EXPECT_EQ(BeliefDynamics(active).covariance_cache_capacity(), 0u);  // state-dependent noise
  LinearSystem large = small.system;
  const int n = 500;
  large.A = Eigen::MatrixXd::Identity(n, n);
  large.B = Eigen::MatrixXd::Zero(n, 1);
  large.C = Eigen::MatrixXd::Identity(2, n);
  large.disturbance = Eigen::MatrixXd::Identity(n, n);
  const std::size_t capacity = BeliefDynamics(large).covariance_cache_capacity();
  EXPECT_GE(capacity, 1u);
  EXPECT_LE(capacity * 2 * n * n * sizeof(double), BeliefDynamics::kCovarianceCacheBytes);
}

TEST(BeliefDynamics, NonPositiveVarianceIsAnErrorNamingExpressionAndState) {
  Problem pb = SpecFromText(R"(
name: bad-noise
system:
  states: [x]
  A: [[1.0]]
  B: [[1.0]]
  C: [[1.0]]
  disturbance: [[0.01]]
  noise: {diagonal: ["x - 1"]}
  input_bounds: {lower: [-5], upper: [5]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [2.0], covariance: [[1.0]]}
predicates:
  p: {h: [1], a: 2.0}
formula: "F p"
)");
  BeliefDynamics dyn(pb);
  try {
    dyn.Step(pb.initial, Eigen::VectorXd::Constant(1, -1.5));
    FAIL() << "expected an error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()),
              "test.yaml: system.noise.diagonal[0]: expression 'x - 1' gives variance -0.5 (not "
              "positive) at state (x=0.5)");
  }
}

TEST(ChanceAtoms, QuantileMatchesNormalTables) {
  // Phi^-1(1 - eps) from standard tables.
  EXPECT_NEAR(ChanceQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(ChanceQuantile(0.1), 1.2815515655446004, 1e-12);
  EXPECT_NEAR(ChanceQuantile(0.05), 1.6448536269514722, 1e-12);
  EXPECT_NEAR(ChanceQuantile(0.025), 1.959963984540054, 1e-12);
  EXPECT_NEAR(ChanceQuantile(0.01), 2.3263478740408408, 1e-12);
  EXPECT_NEAR(ChanceQuantile(0.001), 3.090232306167813, 1e-12);
}

TEST(ChanceAtoms, MarginUsesTheVarianceAlongTheNormal) {
  // g - q sqrt(h'S h) for a dense normal, a sparse one and a zero one, against Eigen's h'S h.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 50; ++trial) {
    Atom atom;
    atom.h = Eigen::VectorXd::Zero(4);
    for (int i = 0; i < 4; ++i)
      if (trial % 3 == 0 || i == trial % 4) atom.h(i) = normal(rng);
    if (trial % 10 == 9) atom.h.setZero();
    atom.a = normal(rng);
    atom.q = 1.6448536269514722;
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j) L(i, j) = normal(rng);
    const Eigen::MatrixXd S = L * L.transpose();
    Eigen::VectorXd m(4);
    for (int i = 0; i < 4; ++i) m(i) = normal(rng);
    const double sd = std::sqrt(std::max(0.0, atom.h.dot(S * atom.h)));
    const double g = atom.a - atom.h.dot(m);
    EXPECT_NEAR(LiteralMargin(atom, false, m, S), g - atom.q * sd, 1e-12 * (1 + S.norm()));
    EXPECT_NEAR(LiteralMargin(atom, true, m, S), -g - atom.q * sd, 1e-12 * (1 + S.norm()));
  }
}

TEST(ChanceAtoms, MarginOfAtomAndNegation) {
  Problem pb = SpecFromText(kScalarSpec);
  const Atom& a = pb.atoms[0];  // x < 2 with eps 0.05
  Eigen::VectorXd m = Eigen::VectorXd::Constant(1, 1.0);
  Eigen::MatrixXd S = Eigen::MatrixXd::Constant(1, 1, 0.25);  // sd 0.5
  const double q = 1.6448536269514722;
  EXPECT_NEAR(LiteralMargin(a, false, m, S), 2.0 - 1.0 - q * 0.5, 1e-12);
  EXPECT_NEAR(LiteralMargin(a, true, m, S), 1.0 - 2.0 - q * 0.5, 1e-12);
  EXPECT_TRUE(LiteralHolds(a, false, m, S));
  EXPECT_FALSE(LiteralHolds(a, true, m, S));
  // An uncertain belief on the boundary: neither the atom nor its negation holds.
  m(0) = 2.0;
  EXPECT_FALSE(LiteralHolds(a, false, m, S));
  EXPECT_FALSE(LiteralHolds(a, true, m, S));
  // Strict inequality: exactly on the boundary with zero covariance is false both ways.
  EXPECT_FALSE(LiteralHolds(a, false, m, Eigen::MatrixXd::Zero(1, 1)));
  EXPECT_FALSE(LiteralHolds(a, true, m, Eigen::MatrixXd::Zero(1, 1)));
}

TEST(ChanceAtoms, PerPredicateEpsSetsTheQuantile) {
  Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  for (const Atom& a : pb.atoms) EXPECT_NEAR(a.q, 1.6448536269514722, 1e-12) << a.name;
}

}  // namespace
}  // namespace idprtl
