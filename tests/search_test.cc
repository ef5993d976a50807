// Tests of the continuous layer: steering primitives (DARE, L1 projection, minimum-norm
// steering) and the Sparse-RRT feasibility search on fixed abstract paths.

#include "idprtl/search.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/spec.h"
#include "idprtl/steering.h"
#include "idprtl/verify.h"
#include "search/cell_test.h"
#include "search/point_index.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SourcePath;
using testing::SpecFromText;

Eigen::MatrixXd DoubleIntegrator(double dt) {
  Eigen::MatrixXd A(2, 2);
  A << 1, dt, 0, 1;
  return A;
}

// --- Riccati and LQR ------------------------------------------------------------------------

TEST(SolveDiscreteRiccati, MatchesALongRiccatiIteration) {
  Eigen::MatrixXd A(3, 3), B(3, 2);
  A << 1.0, 0.2, 0.0, 0.0, 1.0, 0.2, 0.1, 0.0, 0.9;
  B << 0.0, 0.1, 0.2, 0.0, 0.05, 0.3;
  const Eigen::MatrixXd Q = Eigen::Vector3d(1.0, 2.0, 0.5).asDiagonal();
  const Eigen::MatrixXd R = Eigen::Vector2d(0.3, 1.5).asDiagonal();
  std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(A, B, Q, R);
  ASSERT_TRUE(P.has_value());
  // Independent: value iteration of the Riccati difference equation from zero.
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(3, 3);
  for (int k = 0; k < 20000; ++k) {
    const Eigen::MatrixXd S = R + B.transpose() * X * B;
    X = Q + A.transpose() * X * A - A.transpose() * X * B * S.inverse() * B.transpose() * X * A;
  }
  EXPECT_LT((*P - X).norm(), 1e-9 * X.norm());
  const Eigen::MatrixXd F = LqrGain(A, B, R, *P);
  const Eigen::MatrixXd F_iter = (R + B.transpose() * X * B).inverse() * B.transpose() * X * A;
  EXPECT_LT((F - F_iter).norm(), 1e-9 * F_iter.norm());
  // The closed loop is stable.
  Eigen::EigenSolver<Eigen::MatrixXd> es(A - B * F);
  EXPECT_LT(es.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

TEST(SolveDiscreteRiccati, MatchesTheClosedFormForTheScalarIntegrator) {
  // x' = x + u, Q = q, R = r: P^2 - q P - q r = 0, P = (q + sqrt(q^2 + 4 q r)) / 2.
  const double q = 2.0, r = 0.5;
  Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << 1.0;
  B << 1.0;
  Q << q;
  R << r;
  std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(A, B, Q, R);
  ASSERT_TRUE(P.has_value());
  EXPECT_NEAR((*P)(0, 0), (q + std::sqrt(q * q + 4 * q * r)) / 2.0, 1e-12);
}

TEST(SolveDiscreteRiccati, DoubleIntegratorSatisfiesTheEquation) {
  const Eigen::MatrixXd A = DoubleIntegrator(0.2);
  Eigen::MatrixXd B(2, 1);
  B << 0.02, 0.2;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2), R = Eigen::MatrixXd::Identity(1, 1);
  std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(A, B, Q, R);
  ASSERT_TRUE(P.has_value());
  const Eigen::MatrixXd residual =
      A.transpose() * *P * A -
      A.transpose() * *P * B * (R + B.transpose() * *P * B).inverse() * B.transpose() * *P * A + Q -
      *P;
  EXPECT_LT(residual.norm(), 1e-10 * P->norm());
}

// --- L1 projection --------------------------------------------------------------------------

InputBounds Box(Eigen::VectorXd lower, Eigen::VectorXd upper) {
  InputBounds b;
  b.is_box = true;
  b.lower = lower;
  b.upper = upper;
  const int m = static_cast<int>(lower.size());
  b.H = Eigen::MatrixXd::Zero(2 * m, m);
  b.c.resize(2 * m);
  for (int i = 0; i < m; ++i) {
    b.H(2 * i, i) = 1.0;
    b.c(2 * i) = upper(i);
    b.H(2 * i + 1, i) = -1.0;
    b.c(2 * i + 1) = -lower(i);
  }
  return b;
}

TEST(InputProjector, ClipsOnABoxAndMatchesBruteForce) {
  InputProjector projector(Box(Eigen::Vector2d(-1, -0.5), Eigen::Vector2d(1, 2)));
  const Eigen::Vector2d reference(1.7, -3.0);
  const Eigen::VectorXd u = projector.Project(reference);
  EXPECT_DOUBLE_EQ(u(0), 1.0);
  EXPECT_DOUBLE_EQ(u(1), -0.5);
  double best = 1e300;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 500; ++j) {
      const Eigen::Vector2d v(-1 + 2.0 * i / 400, -0.5 + 2.5 * j / 500);
      best = std::min(best, (v - reference).lpNorm<1>());
    }
  EXPECT_NEAR((u - reference).lpNorm<1>(), best, 1e-9);
}

TEST(InputProjector, SolvesTheL1ProblemOnAPolytopeAsBruteForceDoes) {
  // A pentagon.
  InputBounds bounds;
  bounds.is_box = false;
  bounds.H.resize(5, 2);
  bounds.c.resize(5);
  bounds.H << 1, 1, -1, 2, -1, -1, 2, -1, 0, -1;
  bounds.c << 1.0, 2.0, 1.0, 1.5, 0.8;
  InputProjector projector(bounds);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-3.0, 3.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector2d reference(uni(rng), uni(rng));
    const Eigen::VectorXd u = projector.Project(reference);
    EXPECT_TRUE(bounds.Contains(u)) << u.transpose();
    double best = 1e300;
    for (int i = 0; i <= 600; ++i)
      for (int j = 0; j <= 600; ++j) {
        const Eigen::Vector2d v(-3.0 + 6.0 * i / 600, -3.0 + 6.0 * j / 600);
        if ((bounds.H * v - bounds.c).maxCoeff() <= 0.0)
          best = std::min(best, (v - reference).lpNorm<1>());
      }
    // The grid has spacing 0.01: the optimum is at most 2 * 0.01 better than the grid's.
    EXPECT_LE((u - reference).lpNorm<1>(), best + 1e-9);
    EXPECT_GE((u - reference).lpNorm<1>(), best - 0.02);
  }
  // Inside points are returned unchanged.
  const Eigen::Vector2d inside(0.1, 0.1);
  EXPECT_EQ(projector.Project(inside), Eigen::VectorXd(inside));
}

// --- Minimum-norm steering and equilibria --------------------------------------------------

TEST(MinimumNormSteering, LandsOnTheTargetToOneInABillion) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(6, 6);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  for (int i = 0; i < 3; ++i) {
    A(i, 3 + i) = 0.2;
    B(i, i) = 0.02;
    B(3 + i, i) = 0.2;
  }
  Eigen::VectorXd from(6), to(6);
  from << 0.75, 0.75, 0.75, 0.3, -0.2, 0.1;
  to << 2.0, 5.0, 3.4, 0, 0, 0;
  for (int steps : {2, 6, 20}) {
    std::optional<std::vector<Eigen::VectorXd>> U = MinimumNormSteering(A, B, from, to, steps);
    ASSERT_TRUE(U.has_value()) << steps;
    Eigen::VectorXd x = from;
    for (const Eigen::VectorXd& u : *U) x = A * x + B * u;
    EXPECT_LT((x - to).cwiseAbs().maxCoeff(), 1e-9 * to.cwiseAbs().maxCoeff()) << steps;
  }
  // One step cannot reach an arbitrary state of a double integrator.
  EXPECT_FALSE(MinimumNormSteering(A, B, from, to, 1).has_value());
}

TEST(MinimumNormSteering, IsTheMinimumNormSolution) {
  const Eigen::MatrixXd A = DoubleIntegrator(1.0);
  Eigen::MatrixXd B(2, 1);
  B << 0.5, 1.0;
  const Eigen::Vector2d from(0, 0), to(1, 0);
  std::optional<std::vector<Eigen::VectorXd>> U = MinimumNormSteering(A, B, from, to, 3);
  ASSERT_TRUE(U.has_value());
  // Any other solution differs by a null vector of C; perturbing along it only adds norm.
  Eigen::MatrixXd C(2, 3);
  C << (A * A * B), (A * B), B;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(C);
  const Eigen::VectorXd null = lu.kernel().col(0);
  Eigen::Vector3d u((*U)[0](0), (*U)[1](0), (*U)[2](0));
  EXPECT_NEAR(u.dot(null), 0.0, 1e-12);
}

TEST(EquilibriumSet, DoubleIntegratorEquilibriaHaveZeroVelocity) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4), B = Eigen::MatrixXd::Zero(4, 2);
  A(0, 2) = A(1, 3) = 0.1;
  B(0, 0) = B(1, 1) = 0.005;
  B(2, 0) = B(3, 1) = 0.1;
  EquilibriumSet eq(A, B);
  Eigen::VectorXd x, u;
  eq.Nearest(Eigen::Vector4d(1.0, -2.0, 0.5, 0.3), &x, &u);
  EXPECT_LT((x - Eigen::Vector4d(1.0, -2.0, 0, 0)).norm(), 1e-12);
  EXPECT_LT(u.norm(), 1e-12);
  EXPECT_LT((A * x + B * u - x).norm(), 1e-14);
}

// --- Point index ---------------------------------------------------------------------------

TEST(PointIndex, NearestAndRadiusQueriesMatchBruteForceWithRemovals) {
  constexpr int kDim = 6;
  internal::PointIndex index(kDim);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<std::vector<double>> points;
  std::vector<bool> live;
  for (int i = 0; i < 3000; ++i) {
    std::vector<double> p(kDim);
    for (double& x : p) x = uni(rng);
    EXPECT_EQ(index.Add(p.data(), i), static_cast<std::size_t>(i));
    points.push_back(p);
    live.push_back(true);
    if (i % 3 == 2) {
      index.Remove(i - 1);
      live[i - 1] = false;
    }
  }
  EXPECT_EQ(index.size(), 2000);
  auto dist = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (int k = 0; k < kDim; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
    return std::sqrt(d);
  };
  std::vector<std::pair<int, double>> within;
  for (int q = 0; q < 50; ++q) {
    std::vector<double> query(kDim);
    for (double& x : query) x = uni(rng);
    int best = -1;
    std::vector<int> expected;
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      if (!live[i]) continue;
      if (best < 0 || dist(points[i], query) < dist(points[best], query)) best = i;
      if (dist(points[i], query) <= 0.25) expected.push_back(i);
    }
    double d = 0.0;
    EXPECT_EQ(index.Nearest(query.data(), &d), best);
    EXPECT_NEAR(d, dist(points[best], query), 1e-12);
    index.Within(query.data(), 0.25, &within);
    std::vector<int> got;
    for (const auto& [owner, dd] : within) got.push_back(owner);
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected);
  }
}

// Below PointIndex::kLinearPoints the index scans; past it it builds its kd-tree from the
// points so far (removed ones included and then removed). Both answer as brute force does.
TEST(PointIndex, ScanAndLateKdTreeMatchBruteForce) {
  constexpr int kDim = 4;
  const int total = static_cast<int>(internal::PointIndex::kLinearPoints) + 40;
  internal::PointIndex index(kDim);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<std::vector<double>> points;
  std::vector<bool> live;
  auto dist = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (int k = 0; k < kDim; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
    return std::sqrt(d);
  };
  std::vector<std::pair<int, double>> within;
  for (int i = 0; i < total; ++i) {
    std::vector<double> p(kDim);
    for (double& x : p) x = uni(rng);
    index.Add(p.data(), 100 + i);
    points.push_back(p);
    live.push_back(true);
    if (i % 4 == 3) {
      index.Remove(i - 2);
      live[i - 2] = false;
    }
    // Query at every size, so both regimes and the switch between them are covered.
    std::vector<double> query(kDim);
    for (double& x : query) x = uni(rng);
    int best = -1;
    std::vector<int> expected;
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      if (!live[j]) continue;
      if (best < 0 || dist(points[j], query) < dist(points[best], query)) best = j;
      if (dist(points[j], query) <= 0.3) expected.push_back(100 + j);
    }
    double d = -1.0;
    EXPECT_EQ(index.Nearest(query.data(), &d), 100 + best) << "after " << i + 1 << " points";
    EXPECT_NEAR(d, dist(points[best], query), 1e-12);
    index.Within(query.data(), 0.3, &within);
    std::vector<int> got;
    for (size_t k = 0; k < within.size(); ++k) {
      got.push_back(within[k].first);
      if (k > 0) EXPECT_LE(within[k - 1].second, within[k].second);
    }
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected) << "after " << i + 1 << " points";
  }
}

// The compiled required sets of the search give HoldsAtBelief's and HoldsAtMean's truth values,
// on specs with conjunctions, disjunctions and negated box faces, at random beliefs.
TEST(CellTest, AgreesWithHoldsAtBeliefAndHoldsAtMean) {
  for (const char* spec : {"specs/examples/either_or.yaml", "specs/examples/narrow_passage.yaml",
                           "specs/examples/door_puzzle.yaml", "specs/examples/reach_avoid.yaml"}) {
    const Problem pb = LoadSpec(SourcePath(spec));
    std::vector<int> props;
    for (int node = 0; node < pb.formula.size(); ++node)
      if (pb.formula.IsPropositional(node)) props.push_back(node);
    ASSERT_FALSE(props.empty());
    std::mt19937_64 rng(3);
    const int n = pb.system.n();
    int agreed_true = 0;
    for (int trial = 0; trial < 400; ++trial) {
      // A random required set of up to 3 propositional nodes.
      std::vector<int> set;
      const int size = 1 + static_cast<int>(rng() % 3);
      for (int k = 0; k < size; ++k) set.push_back(props[rng() % props.size()]);
      const internal::CellTest test(pb, set);
      Belief b;
      b.mean.resize(n);
      for (int j = 0; j < n; ++j) {
        const double lo = pb.state_bounds.lower(j), hi = pb.state_bounds.upper(j);
        b.mean(j) = std::isfinite(lo) && std::isfinite(hi)
                        ? lo + (hi - lo) * std::uniform_real_distribution<double>(0, 1)(rng)
                        : std::normal_distribution<double>(0, 3)(rng);
      }
      Eigen::MatrixXd L = Eigen::MatrixXd::Random(n, n) * (0.3 * (trial % 4));
      b.covariance = L * L.transpose();
      bool belief = true, mean = true;
      for (int node : set) {
        belief = belief && HoldsAtBelief(pb, node, b);
        mean = mean && HoldsAtMean(pb, node, b.mean);
      }
      EXPECT_EQ(test.Holds(b.mean, b.covariance), belief) << spec << " trial " << trial;
      EXPECT_EQ(test.HoldsAtMean(b.mean), mean) << spec << " trial " << trial;
      agreed_true += belief;
    }
    EXPECT_GT(agreed_true, 0) << spec << ": no random belief satisfied a set";
  }
}

// --- Belief-LQR -----------------------------------------------------------------------------

// A 2-D double integrator whose measurement noise is small only near the line py = 1
// (benchmarks/specs/search_strip.yaml).
std::string StripSpecText() {
  std::ifstream in(SourcePath("benchmarks/specs/search_strip.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(BeliefSteering, AStoppedRunIsThePrefixOfTheFullRun) {
  const Problem pb = SpecFromText(StripSpecText());
  BeliefSteering steering(pb, LqrWeights{1.0, 1.0});
  const Eigen::Vector4d target(8.0, 0.5, 0.0, 0.0);
  const SteeringRun full = steering.SteerLqr(pb.initial, target, Eigen::Vector2d::Zero(), 40);
  ASSERT_EQ(full.inputs.size(), 40u);
  for (int stop_at : {1, 7, 40}) {
    int calls = 0;
    const SteeringRun stopped = steering.SteerLqr(
        pb.initial, target, Eigen::Vector2d::Zero(), 40, [&](const Belief& b) {
          ++calls;
          EXPECT_EQ(b.mean, full.beliefs[calls].mean);  // asked about b_1, b_2, ... in order
          return calls == stop_at;
        });
    ASSERT_EQ(stopped.inputs.size(), static_cast<size_t>(stop_at));
    ASSERT_EQ(stopped.beliefs.size(), static_cast<size_t>(stop_at) + 1);
    for (int k = 0; k < stop_at; ++k) {
      EXPECT_EQ(stopped.inputs[k], full.inputs[k]);  // bit for bit
      EXPECT_EQ(stopped.beliefs[k + 1].mean, full.beliefs[k + 1].mean);
      EXPECT_EQ(stopped.beliefs[k + 1].covariance, full.beliefs[k + 1].covariance);
    }
  }
}

// A 1-D double integrator (dt 0.2) with |v| <= 1 and |a| <= 1.
const char* kRailSpec = R"yaml(
name: rail
system:
  A: [[1, 0.2], [0, 1]]
  B: [[0.02], [0.2]]
  C: [[1, 0]]
  disturbance: {diagonal: [1.0e-10, 1.0e-10]}
  noise: [[1.0e-8]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [0, -1], upper: [100, 1]}
initial:
  mean: [1, 0.9]
  covariance: {diagonal: [1.0e-12, 1.0e-12]}
predicates:
  goal: {box: {x0: [90, 95]}}
formula: "F goal"
)yaml";

TEST(BeliefSteering, LqrRunSaturatesAtAVelocityBoundInsteadOfLeavingIt) {
  const Problem pb = SpecFromText(kRailSpec);
  BeliefSteering steering(pb, LqrWeights{});
  // Far target: the LQR input alone would drive the velocity past 1 at once.
  const SteeringRun run =
      steering.SteerLqr(pb.initial, Eigen::Vector2d(90, 0), Eigen::VectorXd::Zero(1), 40);
  ASSERT_EQ(run.inputs.size(), 40u);
  const Eigen::RowVectorXd gain = steering.gain().row(0);
  const Eigen::VectorXd error = pb.initial.mean - Eigen::Vector2d(90, 0);
  ASSERT_GT(pb.initial.mean(1) + 0.2 * std::min(1.0, -gain.dot(error)), 1.0);  // the plain step
  for (const Belief& b : run.beliefs) EXPECT_TRUE(pb.state_bounds.Contains(b.mean)) << b.mean.transpose();
  for (const Eigen::VectorXd& u : run.inputs) EXPECT_TRUE(pb.input_bounds.Contains(u));
  EXPECT_GT(run.beliefs.back().mean(1), 0.999);  // at the bound, still going
  EXPECT_GT(run.beliefs.back().mean(0), 8.0);
  // Where no input can keep it in (at full speed just short of the upper end), it brakes hard.
  Belief edge = pb.initial;
  edge.mean << 99.9, 1.0;
  const SteeringRun stuck = steering.SteerLqr(edge, Eigen::Vector2d(200, 0), Eigen::VectorXd::Zero(1), 1);
  EXPECT_EQ(stuck.inputs[0](0), -1.0);
}

// --- Feasibility search -------------------------------------------------------------------

int Node(const Problem& pb, const std::string& predicate, bool negated = false) {
  const int i = pb.PredicateIndex(predicate);
  EXPECT_GE(i, 0) << predicate;
  return negated ? pb.predicates[i].negated_node : pb.predicates[i].node;
}

std::vector<int> Sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

void ExpectValid(const Problem& pb, const FeasibilitySearch::Result& r, const AbstractPath& path) {
  ASSERT_TRUE(r.success()) << r.BriefReport() << ": " << r.message;
  ASSERT_TRUE(r.plan.has_value());
  const Plan& plan = *r.plan;
  VerifyResult v = VerifyPlan(pb, plan);
  EXPECT_TRUE(v.valid) << v.message;
  // The verdict the search returns is the verifier's on this very plan.
  ASSERT_TRUE(r.verification.has_value());
  EXPECT_TRUE(r.verification->valid);
  EXPECT_EQ(r.verification->message, v.message);
  // Its beliefs are SimulatePlan's, bit for bit (the search takes them from its warm cache).
  const std::vector<Belief> simulated = SimulatePlan(pb, plan.inputs);
  ASSERT_EQ(simulated.size(), plan.beliefs.size());
  for (size_t k = 0; k < simulated.size(); ++k) {
    EXPECT_EQ(plan.beliefs[k].mean, simulated[k].mean) << k;
    EXPECT_EQ(plan.beliefs[k].covariance, simulated[k].covariance) << k;
  }
  // The index function: from 0, steps of 0 or 1, every required set holds.
  ASSERT_EQ(static_cast<int>(plan.cells.size()), plan.steps() + 1);
  ASSERT_EQ(static_cast<int>(plan.beliefs.size()), plan.steps() + 1);
  EXPECT_EQ(plan.cells.front(), 0);
  const int last = path.loop ? plan.steps() - 1 : plan.steps();
  for (int k = 0; k <= last; ++k) {
    if (k > 0) {
      EXPECT_GE(plan.cells[k] - plan.cells[k - 1], 0) << k;
      EXPECT_LE(plan.cells[k] - plan.cells[k - 1], 1) << k;
    }
    for (int node : path.required[plan.cells[k]])
      EXPECT_TRUE(HoldsAtBelief(pb, node, plan.beliefs[k])) << "position " << k;
  }
  EXPECT_EQ(plan.cells[last], path.size() - 1);
  if (path.loop) {
    ASSERT_TRUE(plan.loop_start.has_value());
    EXPECT_EQ(plan.cells[*plan.loop_start], *path.loop);
    EXPECT_EQ(plan.cells.back(), *path.loop);
    const Eigen::VectorXd gap = plan.beliefs.back().mean - plan.beliefs[*plan.loop_start].mean;
    EXPECT_LT(gap.cwiseAbs().maxCoeff(), 1e-9);
  }
}

const char* kLineSpec = R"yaml(
name: line
system:
  A: [[1]]
  B: [[0.5]]
  C: [[1]]
  disturbance: [[0.0001]]
  noise: [[0.01]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-1], upper: [11]}
initial:
  mean: [0]
  covariance: [[0.01]]
predicates:
  a: {box: {x0: [-0.5, 4.5]}}
  b: {box: {x0: [4, 6.5]}}
  c: {box: {x0: [6, 10]}}
formula: "a & F (b & F c)"
)yaml";

TEST(FeasibilitySearch, FindsTheTargetThatPlainLqrSteeringNeverReaches) {
  const Problem pb = SpecFromText(StripSpecText());
  const int target = Node(pb, "target");
  // Plain LQR steering from the start, however long, never certifies the target: the
  // steady-state deviation on the direct route is too large.
  BeliefSteering steering(pb, LqrWeights{});
  const SteeringRun direct =
      steering.SteerLqr(pb.initial, Eigen::Vector4d(8, 0, 0, 0), Eigen::Vector2d::Zero(), 300);
  for (const Belief& b : direct.beliefs) ASSERT_FALSE(HoldsAtBelief(pb, target, b));
  // The search finds a plan; it detours through the informative strip.
  AbstractPath path;
  path.required = {{}, {target}};
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 1;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
  double max_y = -1e9;
  for (const Belief& b : r.plan->beliefs) max_y = std::max(max_y, b.mean(1));
  EXPECT_GT(max_y, 0.5);
}

TEST(FeasibilitySearch, SingleIntegratorGoesThroughThreeCells) {
  const Problem pb = SpecFromText(kLineSpec);
  AbstractPath path;
  path.required = {{Node(pb, "a")}, {Node(pb, "b")}, {Node(pb, "c")}};
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 3;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
  EXPECT_EQ(r.deepest_cell, 2);
  EXPECT_FALSE(r.plan->loop_start.has_value());
}

TEST(FeasibilitySearch, RetiringDeadEndsSavesIterationsBehindAWall) {
  // The peer harness's deterministic narrow passage (a wall with a 1.0 wide gap): vertices
  // that end at the wall moving into it are dead ends; retiring them leaves the samples to
  // vertices that can still move. Deterministic (fixed seeds).
  const Problem pb = LoadSpec(SourcePath("benchmarks/peers/ompl/specs/narrow_passage_deterministic.yaml"));
  AbstractPath path;
  path.required = {{Node(pb, "wall1", true), Node(pb, "wall2", true)}, {Node(pb, "goal")}};
  long long iterations[2] = {0, 0};
  int retired[2] = {0, 0};
  for (int retire = 0; retire < 2; ++retire)
    for (int seed = 0; seed < 10; ++seed) {
      FeasibilitySearch search(pb);
      FeasibilitySearch::Options options;
      options.seed = seed;
      options.retire_dead_ends = retire == 1;
      const FeasibilitySearch::Result r = search.Search(path, options);
      ExpectValid(pb, r, path);
      iterations[retire] += r.iterations;
      retired[retire] += r.retired_vertices;
    }
  EXPECT_EQ(retired[0], 0);
  EXPECT_GT(retired[1], 0);
  EXPECT_LT(iterations[1], iterations[0]) << "on " << iterations[1] << ", off " << iterations[0];
}

TEST(FeasibilitySearch, RetiringDeadEndsOnActivePerceptionKeepsEveryPlanValid) {
  // Active perception through the narrow passage (state-dependent noise): dead ends are
  // retired, every plan verifies, and no candidate plan is rejected.
  const Problem pb = LoadSpec(SourcePath("specs/examples/narrow_passage_active.yaml"));
  AbstractPath path;
  path.required = {{Node(pb, "wall1", true), Node(pb, "wall2", true)},
                   {Node(pb, "wall1", true), Node(pb, "wall2", true), Node(pb, "goal")}};
  path.loop = 1;  // F G goal: the plan ends hovering in the goal
  int retired = 0;
  for (int seed = 0; seed < 6; ++seed) {
    FeasibilitySearch search(pb);
    FeasibilitySearch::Options options;
    options.seed = seed;
    const FeasibilitySearch::Result r = search.Search(path, options);
    ExpectValid(pb, r, path);
    EXPECT_EQ(r.verification_failures, 0) << seed;
    retired += r.retired_vertices;
  }
  EXPECT_GT(retired, 0);
}

// The line spec with cell c narrowed to [6, 6.09]: no belief can ever be certain enough for it.
Problem NarrowCellProblem() {
  std::string spec = kLineSpec;
  const std::string c = "c: {box: {x0: [6, 10]}}";
  spec.replace(spec.find(c), c.size(), "c: {box: {x0: [6, 6.09]}}");
  return SpecFromText(spec);
}

AbstractPath ThreeCellPath(const Problem& pb) {
  AbstractPath path;
  path.required = {{Node(pb, "a")}, {Node(pb, "b")}, {Node(pb, "c")}};
  return path;
}

TEST(FeasibilitySearch, CovarianceThatCanNeverFitFailsAndReportsTheDeepestCell) {
  // Cell 2 wants x in [6, 6.09] with 95%: sd < 0.027, but the steady-state sd of the filter
  // is 0.031 (P^2 + R P - R W = 0 with R = 1e-4, W = 0.01).
  const Problem pb = NarrowCellProblem();
  const AbstractPath path = ThreeCellPath(pb);
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.samples_per_cell = 300;
  const FeasibilitySearch::Result r = search.Search(path, options);
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.status, FeasibilitySearch::Status::kExhausted);
  EXPECT_EQ(r.deepest_cell, 1);
  EXPECT_FALSE(r.only_loop_failed);
  EXPECT_FALSE(r.plan.has_value());
  EXPECT_EQ(r.iterations, 900);
}

// stall_cells: the same stuck search ends after stall_cells * N iterations without a deeper
// cell (here 1 * 300 after cell 1 was reached), and a limit of as many cells as the path has
// changes nothing (the budget N (K + 1) comes first).
TEST(FeasibilitySearch, StalledSearchEndsEarlyAndShortPathsAreUnaffected) {
  const Problem pb = NarrowCellProblem();
  const AbstractPath path = ThreeCellPath(pb);
  FeasibilitySearch::Options options;
  options.samples_per_cell = 300;
  options.stall_cells = 1;
  FeasibilitySearch stalled_search(pb);
  const FeasibilitySearch::Result stalled = stalled_search.Search(path, options);
  EXPECT_FALSE(stalled.success());
  EXPECT_EQ(stalled.status, FeasibilitySearch::Status::kExhausted);
  EXPECT_EQ(stalled.deepest_cell, 1);
  EXPECT_LT(stalled.iterations, 900);
  EXPECT_GE(stalled.iterations, 300);
  EXPECT_NE(stalled.message.find("stalled (no deeper cell in 300 iterations)"), std::string::npos)
      << stalled.message;
  options.stall_cells = 3;
  FeasibilitySearch full_search(pb);
  const FeasibilitySearch::Result full = full_search.Search(path, options);
  EXPECT_EQ(full.iterations, 900);
  EXPECT_EQ(full.message.find("stalled"), std::string::npos) << full.message;
  options.stall_cells = -1;
  FeasibilitySearch bad(pb);
  EXPECT_THROW(bad.Search(path, options), std::invalid_argument);
}

// The paper's quadrotor along home -> ... -> pole1 -> ... -> pole2 -> ... -> home (loop).
AbstractPath QuadrotorPath(const Problem& pb) {
  const int safe = Node(pb, "line", true);
  AbstractPath path;
  path.required = {{safe}, Sorted({safe, Node(pb, "pole1")}),
                   {safe}, Sorted({safe, Node(pb, "pole2")}),
                   {safe}, Sorted({safe, Node(pb, "home")})};
  path.loop = 5;
  return path;
}

TEST(FeasibilitySearch, QuadrotorVisitsBothPolesAndHoversAtHome) {
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  const AbstractPath path = QuadrotorPath(pb);
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 1;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
}

TEST(FeasibilitySearch, QuadrotorFollowsThePaperFormulasPath) {
  // G !line & F((pole1 | pline) U pole2) & F G home along
  // {!line}, {!line, pole1 | pline}, {!line, pole2}, {!line}, {!line, home} (loop).
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  const int pole1 = Node(pb, "pole1"), pline = Node(pb, "pline");
  int either = -1;
  for (int node : pb.formula.StateSubformulas()) {
    const FormulaNode& f = pb.formula.node(node);
    if (f.kind == NodeKind::kOr &&
        ((f.left == pole1 && f.right == pline) || (f.left == pline && f.right == pole1)))
      either = node;
  }
  ASSERT_GE(either, 0);
  const int safe = Node(pb, "line", true);
  AbstractPath path;
  path.required = {{safe},
                   Sorted({safe, either}),
                   Sorted({safe, Node(pb, "pole2")}),
                   {safe},
                   Sorted({safe, Node(pb, "home")})};
  path.loop = 4;
  // One search call of 10,000 samples, over 20 seeds: a single seed is a coin toss of the
  // search's units (search_units.h), 20 are a measure. 20 of 20 succeed (2026-12-24; 19 with
  // the equal-range units tried first, docs/semantics.md "Units").
  int solved = 0;
  for (int seed = 0; seed < 20; ++seed) {
    FeasibilitySearch search(pb);
    FeasibilitySearch::Options options;
    options.seed = seed;
    const FeasibilitySearch::Result r = search.Search(path, options);
    if (!r.success()) continue;
    ++solved;
    ExpectValid(pb, r, path);
  }
  EXPECT_GE(solved, 18);
}

TEST(FeasibilitySearch, PolytopeInputBoundsAreRespectedAlongTheWholePlan) {
  // Reach-avoid with the diamond |ax| + |ay| <= 1 as input set: the L1 projection is an LP and
  // the loop closing must find admissible minimum-norm inputs.
  std::ifstream in(SourcePath("benchmarks/specs/search_reach_avoid.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string spec = text.str();
  const std::string box = "input_bounds: {lower: [-1, -1], upper: [1, 1]}";
  spec.replace(spec.find(box), box.size(),
               "input_bounds: {H: [[1, 1], [1, -1], [-1, 1], [-1, -1]], c: [1, 1, 1, 1]}");
  const Problem pb = SpecFromText(spec);
  ASSERT_FALSE(pb.input_bounds.is_box);
  const int safe = Node(pb, "obstacle", true);
  AbstractPath path;
  path.required = {{safe}, Sorted({safe, Node(pb, "goal")})};
  path.loop = 1;
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 3;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
  bool saturated = false;
  for (const Eigen::VectorXd& u : r.plan->inputs) {
    EXPECT_TRUE(pb.input_bounds.Contains(u));
    saturated = saturated || u.lpNorm<1>() > 1.0 - 1e-6;
  }
  EXPECT_TRUE(saturated);  // the bounds were active somewhere, so the LP mattered
}


TEST(FeasibilitySearch, SameSeedGivesTheSamePlanBitForBit) {
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  const AbstractPath path = QuadrotorPath(pb);
  FeasibilitySearch::Options options;
  options.seed = 5;
  FeasibilitySearch first(pb), second(pb);
  const FeasibilitySearch::Result a = first.Search(path, options);
  const FeasibilitySearch::Result b = second.Search(path, options);
  ASSERT_TRUE(a.success()) << a.BriefReport();
  ASSERT_TRUE(b.success()) << b.BriefReport();
  ASSERT_EQ(a.plan->steps(), b.plan->steps());
  EXPECT_EQ(a.plan->loop_start, b.plan->loop_start);
  EXPECT_EQ(a.plan->cells, b.plan->cells);
  for (int k = 0; k < a.plan->steps(); ++k) {
    ASSERT_EQ(a.plan->inputs[k].size(), b.plan->inputs[k].size());
    for (Eigen::Index i = 0; i < a.plan->inputs[k].size(); ++i)
      ASSERT_EQ(a.plan->inputs[k](i), b.plan->inputs[k](i)) << "step " << k;
  }
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.vertices, b.vertices);
  // Another seed explores differently.
  options.seed = 6;
  FeasibilitySearch third(pb);
  const FeasibilitySearch::Result c = third.Search(path, options);
  EXPECT_NE(c.iterations, a.iterations);
}

TEST(FeasibilitySearch, LoopOverTwoCellsClosesExactly) {
  // Back and forth between a and b forever: the loop covers cells 0..1 and closes on a mean
  // in cell 0.
  std::string spec = kLineSpec;
  const std::string f = "formula: \"a & F (b & F c)\"";
  spec.replace(spec.find(f), f.size(), "formula: \"G F a & G F b\"");
  const Problem pb = SpecFromText(spec);
  AbstractPath path;
  path.required = {{Node(pb, "a")}, {Node(pb, "b")}};
  path.loop = 0;
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 2;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
  EXPECT_GT(r.closing_attempts, 0);
}

TEST(FeasibilitySearch, OneCellLoopHoversUntilTheCovarianceSettles) {
  std::string spec = kLineSpec;
  const std::string f = "formula: \"a & F (b & F c)\"";
  spec.replace(spec.find(f), f.size(), "formula: \"F G b\"");
  const Problem pb = SpecFromText(spec);
  AbstractPath path;
  path.required = {{}, {Node(pb, "b")}};
  path.loop = 1;
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 4;
  const FeasibilitySearch::Result r = search.Search(path, options);
  ExpectValid(pb, r, path);
  const Plan& plan = *r.plan;
  // The loop is one hover step at an equilibrium whose covariance has settled.
  EXPECT_EQ(*plan.loop_start, plan.steps() - 1);
  const Eigen::MatrixXd& S_l = plan.beliefs[*plan.loop_start].covariance;
  const Eigen::MatrixXd& S_H = plan.beliefs.back().covariance;
  EXPECT_LT((S_H - S_l).norm(), 1e-9 * S_l.norm());
}

TEST(FeasibilitySearch, SingleCellLoopCanStartAtTheRoot) {
  std::string spec = kLineSpec;
  const std::string f = "formula: \"a & F (b & F c)\"";
  spec.replace(spec.find(f), f.size(), "formula: \"G a\"");
  const Problem pb = SpecFromText(spec);
  AbstractPath path;
  path.required = {{Node(pb, "a")}};
  path.loop = 0;
  FeasibilitySearch search(pb);
  const FeasibilitySearch::Result r = search.Search(path, {});
  ExpectValid(pb, r, path);
  EXPECT_EQ(r.iterations, 0);  // closed from the root before any sampling
}

TEST(FeasibilitySearch, ReusesTheTreeOfASharedRequiredPrefix) {
  std::string spec = kLineSpec;
  const std::string f = "formula: \"a & F (b & F c)\"";
  spec.replace(spec.find(f), f.size(), "formula: \"a & F (b & F (c | d))\"");
  spec.replace(spec.find("formula:"), 0, "  d: {box: {x0: [6.2, 8]}}\n");
  const Problem pb = SpecFromText(spec);
  AbstractPath first;
  first.required = {{Node(pb, "a")}, {Node(pb, "b")}, {Node(pb, "c")}};
  // The second path shares R_0 and R_1, then asks for d instead of c.
  AbstractPath second;
  second.required = {{Node(pb, "a")}, {Node(pb, "b")}, {Node(pb, "d")}};
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.seed = 8;
  const FeasibilitySearch::Result r1 = search.Search(first, options);
  ExpectValid(pb, r1, first);
  EXPECT_EQ(r1.reused_cells, 0);
  EXPECT_EQ(r1.reused_vertices, 0);
  const FeasibilitySearch::Result r2 = search.Search(second, options);
  EXPECT_EQ(r2.reused_cells, 2);
  EXPECT_GT(r2.reused_vertices, 1);
  // Reused vertices are in cells 0 and 1 only: cell 2 of the plan satisfies d, not c.
  ExpectValid(pb, r2, second);
  // Without reuse nothing is kept.
  FeasibilitySearch fresh(pb);
  options.reuse_trees = false;
  EXPECT_EQ(fresh.Search(first, options).reused_cells, 0);
  EXPECT_EQ(fresh.Search(second, options).reused_cells, 0);
}

TEST(FeasibilitySearch, StopsWhenTheStopFlagIsRaised) {
  const Problem pb = LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml"));
  FeasibilitySearch search(pb);
  std::atomic<bool> stop{true};
  const FeasibilitySearch::Result r = search.Search(QuadrotorPath(pb), {}, &stop);
  EXPECT_EQ(r.status, FeasibilitySearch::Status::kStopped);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_FALSE(r.plan.has_value());
}

TEST(FeasibilitySearch, RespectsTheTimeBudget) {
  // The impossible path with a huge sample budget: only the clock ends it.
  const Problem pb = NarrowCellProblem();
  const AbstractPath path = ThreeCellPath(pb);
  FeasibilitySearch search(pb);
  FeasibilitySearch::Options options;
  options.samples_per_cell = 100000000;
  options.time_budget = 0.3;
  const FeasibilitySearch::Result r = search.Search(path, options);
  EXPECT_EQ(r.status, FeasibilitySearch::Status::kTimeout);
  EXPECT_GE(r.seconds, 0.3);
  EXPECT_LT(r.seconds, 0.6);
}

TEST(FeasibilitySearchOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(FeasibilitySearch::Options{}.IsValid(&error)) << error;
}

TEST(FeasibilitySearchOptions, InvalidFieldsAreNamed) {
  FeasibilitySearch::Options options;
  options.samples_per_cell = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "samples_per_cell: must be >= 1");
  options = {};
  options.next_cell_probability = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "next_cell_probability: must be in [0, 1]");
  options = {};
  options.time_budget = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "time_budget: must be positive");
  const Problem pb = SpecFromText(kLineSpec);
  FeasibilitySearch search(pb);
  AbstractPath path;
  path.required = {{Node(pb, "a")}};
  try {
    search.Search(path, options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FeasibilitySearch::Options: time_budget: must be positive");
  }
}

TEST(FeasibilitySearch, MalformedPathsThrowWithAMessage) {
  const Problem pb = SpecFromText(kLineSpec);
  FeasibilitySearch search(pb);
  AbstractPath path;
  try {
    search.Search(path, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "abstract path: no cells");
  }
  path.required = {{Node(pb, "a")}};
  path.loop = 1;
  try {
    search.Search(path, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "abstract path: loop 1 is out of range (the path has 1 cells)");
  }
  path.loop.reset();
  path.required = {{pb.formula.root()}};
  try {
    search.Search(path, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "abstract path: required[0] holds node " +
                                         std::to_string(pb.formula.root()) +
                                         ", which is not a propositional node of the formula");
  }
}

TEST(FeasibilitySearch, InitialBeliefOutsideTheFirstCellFailsAtOnce) {
  const Problem pb = SpecFromText(kLineSpec);
  AbstractPath path;
  path.required = {{Node(pb, "b")}, {Node(pb, "c")}};
  FeasibilitySearch search(pb);
  const FeasibilitySearch::Result r = search.Search(path, {});
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.deepest_cell, -1);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.message, "the initial belief does not satisfy the required set of cell 0");
}

}  // namespace
}  // namespace idprtl
