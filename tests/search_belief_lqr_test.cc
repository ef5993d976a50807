// Tests of the belief-LQR (iLQR over (m, vech S), src/search/belief_lqr.h): the linearization
// against finite differences of the true belief step, the adjoint gradient against finite
// differences of the cost, monotone cost decrease and a smaller final covariance than LQR on a
// state-dependent-noise problem, and plans found with it pass VerifyPlan.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/search.h"
#include "idprtl/spec.h"
#include "idprtl/steering.h"
#include "idprtl/verify.h"
#include "search/belief_lqr.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::BeliefLqr;
using internal::BeliefLqrOptions;
using internal::BeliefLqrResult;
using internal::BeliefLqrWeights;
using internal::Unvech;
using internal::Vech;
using internal::VechSize;
using testing::SourcePath;
using testing::SpecFromText;

// A 2-D double integrator with a smooth beacon field (variance 0.0004 at (5, 1.5), about 0.5 far
// away): benchmarks/specs/search_beacon_smooth.yaml.
Problem SmoothBeacon() {
  std::ifstream in(SourcePath("benchmarks/specs/search_beacon_smooth.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  return SpecFromText(text.str());
}

TEST(BeliefLqr, VechRoundTrips) {
  Eigen::MatrixXd S(3, 3);
  S << 4, 1, 2, 1, 5, 3, 2, 3, 6;
  const Eigen::VectorXd s = Vech(S);
  ASSERT_EQ(s.size(), VechSize(3));
  EXPECT_EQ(s(0), 4);
  EXPECT_EQ(s(1), 1);
  EXPECT_EQ(s(3), 5);
  EXPECT_EQ(Unvech(s, 3), S);
}

// The Jacobians of LinearizeBeliefStep against central differences of BeliefDynamics::Step in
// every coordinate of (m, vech S) and u.
TEST(BeliefLqr, LinearizationMatchesFiniteDifferencesOfTheBeliefStep) {
  const Problem pb = SmoothBeacon();
  const BeliefSteering steering(pb, LqrWeights{});
  ASSERT_EQ(steering.noise_variables(), (std::vector<int>{0, 1}));
  const BeliefDynamics dynamics(pb);
  const int n = pb.system.n();
  const int N = VechSize(n);
  Belief b;
  b.mean = Eigen::Vector4d(4.2, 0.8, 0.5, 0.3);  // where W changes fast
  Eigen::MatrixXd L = Eigen::MatrixXd::Random(n, n);
  b.covariance = 0.05 * L * L.transpose() + 0.01 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::Vector2d u(0.3, -0.6);
  const internal::BeliefStepJacobian jac =
      internal::LinearizeBeliefStep(pb.system, steering.noise_variables(), b, u);
  ASSERT_EQ(jac.Fx.rows(), n + N);
  ASSERT_EQ(jac.Fx.cols(), n + N);
  ASSERT_EQ(jac.Fu.cols(), 2);
  auto state = [&](const Belief& x) {
    Eigen::VectorXd v(n + N);
    v << x.mean, Vech(x.covariance);
    return v;
  };
  auto step = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& uu) {
    Belief in{x.head(n), Unvech(x.tail(N), n)};
    return state(dynamics.Step(in, uu));
  };
  const Eigen::VectorXd x0 = state(b);
  const double h = 1e-5;
  double worst = 0.0;
  for (int i = 0; i < n + N; ++i) {
    Eigen::VectorXd plus = x0, minus = x0;
    plus(i) += h;
    minus(i) -= h;
    const Eigen::VectorXd fd = (step(plus, u) - step(minus, u)) / (2 * h);
    worst = std::max(worst, (fd - jac.Fx.col(i)).lpNorm<Eigen::Infinity>() /
                                (1e-3 + jac.Fx.col(i).lpNorm<Eigen::Infinity>()));
  }
  for (int i = 0; i < 2; ++i) {
    Eigen::VectorXd up = u, um = u;
    up(i) += h;
    um(i) -= h;
    const Eigen::VectorXd fd = (step(x0, up) - step(x0, um)) / (2 * h);
    worst = std::max(worst, (fd - jac.Fu.col(i)).lpNorm<Eigen::Infinity>() /
                                (1e-3 + jac.Fu.col(i).lpNorm<Eigen::Infinity>()));
  }
  EXPECT_LT(worst, 1e-5);
  // The covariance does depend on the mean here (dS'/dm through W(m)).
  EXPECT_GT(jac.Fx.bottomLeftCorner(N, n).norm(), 1e-3);
}

// The adjoint recursion of the backward pass gives the gradient of the true cost.
TEST(BeliefLqr, AdjointGradientMatchesFiniteDifferencesOfTheCost) {
  const Problem pb = SmoothBeacon();
  const BeliefSteering steering(pb, LqrWeights{});
  const BeliefLqr blqr(steering, LqrWeights{});
  const BeliefDynamics dynamics(pb);
  const Eigen::Vector4d target(7.0, 0.0, 0.0, 0.0);
  const Eigen::Vector2d u_eq = Eigen::Vector2d::Zero();
  const BeliefLqrWeights weights{50.0, 2.0};
  const SteeringRun run = steering.SteerLqr(pb.initial, target, u_eq, 12);
  auto cost_of = [&](const std::vector<Eigen::VectorXd>& inputs) {
    SteeringRun r;
    r.inputs = inputs;
    r.beliefs = {pb.initial};
    for (const Eigen::VectorXd& u : inputs) r.beliefs.push_back(dynamics.Step(r.beliefs.back(), u));
    return blqr.Cost(r, target, u_eq, weights);
  };
  const std::vector<Eigen::VectorXd> grad = blqr.InputGradient(run, target, u_eq, weights);
  ASSERT_EQ(grad.size(), run.inputs.size());
  const double h = 1e-6;
  for (size_t k = 0; k < run.inputs.size(); ++k)
    for (int i = 0; i < 2; ++i) {
      std::vector<Eigen::VectorXd> plus = run.inputs, minus = run.inputs;
      plus[k](i) += h;
      minus[k](i) -= h;
      const double fd = (cost_of(plus) - cost_of(minus)) / (2 * h);
      EXPECT_NEAR(grad[k](i), fd, 1e-5 * (1.0 + std::abs(fd))) << "k " << k << " i " << i;
    }
}

// On the smooth beacon, iLQR from the LQR run lowers the cost every round and ends with a
// smaller covariance than the LQR run, inside the input bounds.
TEST(BeliefLqr, IteratesLowerTheCostAndTheFinalCovarianceBelowLqr) {
  const Problem pb = SmoothBeacon();
  const BeliefSteering steering(pb, LqrWeights{});
  const BeliefLqr blqr(steering, LqrWeights{});
  const Eigen::Vector4d target(7.0, 0.0, 0.0, 0.0);
  const Eigen::Vector2d u_eq = Eigen::Vector2d::Zero();
  const SteeringRun lqr = steering.SteerLqr(pb.initial, target, u_eq, 30);
  BeliefLqrOptions options;
  options.max_iterations = 10;
  // A weight at which the final covariance matters against 30 steps of tracking a target 7 away.
  const BeliefLqrResult r =
      blqr.Optimize(target, u_eq, lqr, BeliefLqrWeights{1000.0, 0.0}, options);
  ASSERT_GE(r.rounds, 3);
  ASSERT_EQ(r.costs.size(), static_cast<size_t>(r.rounds) + 1);
  for (size_t i = 1; i < r.costs.size(); ++i) EXPECT_LT(r.costs[i], r.costs[i - 1]) << i;
  const double trace_lqr = lqr.beliefs.back().covariance.trace();
  const double trace_blqr = r.run.beliefs.back().covariance.trace();
  EXPECT_LT(trace_blqr, 0.8 * trace_lqr) << trace_lqr << " vs " << trace_blqr;
  // One round is not the optimum: the later rounds lower the cost further.
  EXPECT_LT(r.costs.back(), r.costs[1] - 1e-3 * std::abs(r.costs[1]));
  ASSERT_EQ(r.run.inputs.size(), lqr.inputs.size());
  for (const Eigen::VectorXd& u : r.run.inputs) EXPECT_TRUE(pb.input_bounds.Contains(u));
  // The beliefs are the true belief dynamics of the inputs.
  const BeliefDynamics dynamics(pb);
  Belief b = pb.initial;
  for (size_t k = 0; k < r.run.inputs.size(); ++k) {
    b = dynamics.Step(b, r.run.inputs[k]);
    EXPECT_EQ(b.mean, r.run.beliefs[k + 1].mean);
  }
  // The steering entry point gives the same run.
  const SteeringRun via = steering.SteerBeliefLqr(pb.initial, target, u_eq, lqr, 1000.0,
                                                  options.max_shift, 0.0, options.max_iterations);
  ASSERT_EQ(via.inputs.size(), r.run.inputs.size());
  for (size_t k = 0; k < via.inputs.size(); ++k) EXPECT_EQ(via.inputs[k], r.run.inputs[k]);
}

TEST(BeliefLqr, ZeroCovarianceWeightLeavesTheLqrRun) {
  const Problem pb = SmoothBeacon();
  const BeliefSteering steering(pb, LqrWeights{});
  const BeliefLqr blqr(steering, LqrWeights{});
  const Eigen::Vector4d target(7.0, 0.0, 0.0, 0.0);
  const SteeringRun lqr = steering.SteerLqr(pb.initial, target, Eigen::Vector2d::Zero(), 20);
  const BeliefLqrResult r = blqr.Optimize(target, Eigen::Vector2d::Zero(), lqr,
                                          BeliefLqrWeights{0.0, 0.0}, BeliefLqrOptions{});
  EXPECT_EQ(r.rounds, 0);
  ASSERT_EQ(r.run.inputs.size(), lqr.inputs.size());
  for (size_t k = 0; k < lqr.inputs.size(); ++k) EXPECT_EQ(r.run.inputs[k], lqr.inputs[k]);
}

// Plans found by the search with the belief-LQR on pass VerifyPlan.
TEST(BeliefLqr, SearchPlansWithItPassVerifyPlan) {
  const Problem pb = SmoothBeacon();
  AbstractPath path;
  path.required = {{}, {pb.predicates[pb.PredicateIndex("target")].node}};
  int solved = 0;
  for (int seed = 0; seed < 3; ++seed) {
    FeasibilitySearch search(pb);
    FeasibilitySearch::Options options;
    options.belief_lqr = true;
    options.seed = static_cast<std::uint64_t>(seed);
    options.time_budget = 10.0;
    const FeasibilitySearch::Result r = search.Search(path, options);
    if (!r.success()) continue;
    ++solved;
    const VerifyResult v = VerifyPlan(pb, *r.plan);
    EXPECT_TRUE(v.valid) << "seed " << seed;
  }
  EXPECT_GE(solved, 2);
}

}  // namespace
}  // namespace idprtl
