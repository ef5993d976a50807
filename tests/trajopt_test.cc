// Tests of the convex trajectory stage (trajopt.h): LP cases with known answers, loop closure,
// counterexample cells, and the portfolio's plans on the example suite.

#include "idprtl/trajopt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <limits>

#include "idprtl/control.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"
#include "trajopt/sparse_lp.h"

namespace idprtl {
namespace {

using testing::SourcePath;
using testing::SpecFromText;

// A 1-D double integrator, dt = 1: p += v + a/2, v += a, |a| <= 1, from rest at p = 0, with
// vanishing noise. Under full thrust p_k = k^2 / 2: p_2 = 2, p_3 = 4.5, p_4 = 8.
// near: p > 1, far: p > 4.5, low: p < 0.5, beyond: p > 30 (outside the state bounds).
std::string Line(const std::string& formula) {
  return R"(
name: line
system:
  states: [p, v]
  inputs: [a]
  A: [[1, 1], [0, 1]]
  B: [[0.5], [1]]
  C: [[1, 0]]
  disturbance: {diagonal: [1e-12, 1e-12]}
  noise: {diagonal: [1e-10]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-20, -10], upper: [20, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1e-14, 1e-14]}
predicates:
  near: {h: [-1, 0], a: -1.0}
  far: {h: [-1, 0], a: -4.5}
  low: {h: [1, 0], a: 0.5}
  beyond: {h: [-1, 0], a: -30}
formula: ")" + formula + "\"\n";
}
const std::string kLine = Line("F (near & F far)");
const std::string kPatrol = Line("G F low & G F near");

int Node(const Problem& pb, const std::string& predicate) {
  return pb.predicates[pb.PredicateIndex(predicate)].node;
}

AbstractPath Path(std::vector<std::vector<int>> required, std::optional<int> loop = std::nullopt) {
  AbstractPath p;
  p.labels = required;
  p.required = std::move(required);
  p.loop = loop;
  return p;
}

ConvexStage::Options WithSolver(ConvexStage::LpSolver solver) {
  ConvexStage::Options o;
  o.solver = solver;
  o.minimal_durations = true;
  return o;
}

class ConvexStageBothSolvers : public ::testing::TestWithParam<ConvexStage::LpSolver> {};

TEST_P(ConvexStageBothSolvers, TwoCellPathGetsItsMinimalDuration) {
  const Problem pb = SpecFromText(kLine);
  ConvexStage stage(pb);
  // p_3 <= 4.5 under any admissible inputs, so `far` (p > 4.5) needs 4 steps.
  const ConvexStage::Result r = stage.Solve(Path({{}, {Node(pb, "far")}}), WithSolver(GetParam()));
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.durations, (std::vector<int>{4, 1}));
  ASSERT_TRUE(r.plan);
  EXPECT_EQ(r.plan->steps(), 4);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  // And 3 steps are not enough.
  const ConvexStage::Result three = stage.SolveWithDurations(Path({{}, {Node(pb, "far")}}), {3, 1}, WithSolver(GetParam()));
  EXPECT_EQ(three.status, ConvexStage::Status::kInfeasible);
  EXPECT_EQ(three.failed_cell, 1);
}

TEST_P(ConvexStageBothSolvers, CellTooFarForTheGivenStepsIsInfeasibleAndNamed) {
  const Problem pb = SpecFromText(kLine);
  ConvexStage stage(pb);
  const AbstractPath path = Path({{}, {Node(pb, "near")}, {Node(pb, "far")}});
  // near at position 1 needs p_1 > 1, but p_1 <= 0.5: cell 1 fails although cell 2 has time.
  ConvexStage::Result r = stage.SolveWithDurations(path, {1, 1, 5}, WithSolver(GetParam()));
  EXPECT_EQ(r.status, ConvexStage::Status::kInfeasible);
  EXPECT_EQ(r.failed_cell, 1) << r.message;
  EXPECT_FALSE(r.plan);
  // near at position 2 (p_2 <= 2) is fine, far at position 3 (p_3 <= 4.5) is not: cell 2.
  r = stage.SolveWithDurations(path, {2, 1, 1}, WithSolver(GetParam()));
  EXPECT_EQ(r.status, ConvexStage::Status::kInfeasible);
  EXPECT_EQ(r.failed_cell, 2) << r.message;
  // With one more step it is feasible, and the plan verifies.
  r = stage.SolveWithDurations(path, {2, 2, 1}, WithSolver(GetParam()));
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  // The duration search finds the same least durations.
  r = stage.Solve(path, WithSolver(GetParam()));
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.durations, (std::vector<int>{2, 2, 1}));
}

TEST_P(ConvexStageBothSolvers, UnreachableCellIsTheCounterexample) {
  const Problem pb = SpecFromText(Line("F (near & F beyond)"));
  ConvexStage::Options o = WithSolver(GetParam());
  o.max_steps_per_cell = 20;
  ConvexStage stage(pb);
  // beyond lies outside the state bounds: no duration reaches it, and the LP says which cell.
  const ConvexStage::Result r = stage.Solve(Path({{}, {Node(pb, "near")}, {Node(pb, "beyond")}}), o);
  EXPECT_EQ(r.status, ConvexStage::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.failed_cell, 2);
  EXPECT_FALSE(r.only_loop_failed);
  EXPECT_FALSE(r.plan);
}

TEST_P(ConvexStageBothSolvers, LoopClosureIsExact) {
  const Problem pb = SpecFromText(kPatrol);
  ConvexStage stage(pb);
  // Patrol: from rest at 0 to near, then back and forth between low and near.
  const AbstractPath path = Path({{}, {Node(pb, "near")}, {Node(pb, "low")}}, 1);
  const ConvexStage::Result r = stage.Solve(path, WithSolver(GetParam()));
  ASSERT_TRUE(r.success()) << r.message;
  const Plan& plan = *r.plan;
  ASSERT_TRUE(plan.loop_start);
  const int l = *plan.loop_start, H = plan.steps();
  const Eigen::VectorXd gap = plan.beliefs[H].mean - plan.beliefs[l].mean;
  EXPECT_LE(gap.cwiseAbs().maxCoeff(), 1e-9 * (1.0 + plan.beliefs[l].mean.cwiseAbs().maxCoeff()));
  EXPECT_EQ(plan.cells[l], 1);
  EXPECT_EQ(plan.cells[H], 1);
  const VerifyResult v = VerifyPlan(pb, plan);
  EXPECT_TRUE(v.valid) << v.message;
}

// A long patrol (150 cells alternating near and low, then a loop over the last two): past 128
// positions the duration probes solve windows at the end of the path (the last LP is then
// smaller than the whole path's), and the plan is as valid as the one from whole-prefix LPs.
TEST(ConvexStage, LongHorizonWindowsGiveAVerifiedPlan) {
  const Problem pb = SpecFromText(kPatrol);
  std::vector<std::vector<int>> required{{}};
  for (int i = 0; i < 150; ++i) required.push_back({Node(pb, i % 2 ? "low" : "near")});
  const AbstractPath path = Path(required, static_cast<int>(required.size()) - 2);
  ConvexStage::Options windows;
  ConvexStage::Options whole;
  whole.window_after_positions = 0;
  ConvexStage a(pb), b(pb);
  const ConvexStage::Result w = a.Solve(path, windows);
  const ConvexStage::Result f = b.Solve(path, whole);
  ASSERT_TRUE(w.success()) << w.message;
  ASSERT_TRUE(f.success()) << f.message;
  EXPECT_GT(w.plan->steps(), 2 * windows.window_after_positions);
  EXPECT_TRUE(VerifyPlan(pb, *w.plan).valid);
  EXPECT_TRUE(VerifyPlan(pb, *f.plan).valid);
  // Whole-prefix LPs end with the whole path's columns (n = 2 means per position, 2 m = 2
  // input parts per step); the windowed run's last LP is a window.
  EXPECT_EQ(f.lp_columns, 2 * (f.plan->steps() + 1) + 2 * f.plan->steps());
  EXPECT_LT(w.lp_columns, f.lp_columns / 2);
  ASSERT_TRUE(w.plan->loop_start);
  EXPECT_EQ(w.plan->cells[*w.plan->loop_start], path.size() - 2);
  ConvexStage::Options bad;
  bad.window_after_positions = -1;
  EXPECT_THROW(a.Solve(path, bad), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Solvers, ConvexStageBothSolvers,
                         ::testing::Values(ConvexStage::LpSolver::kClp, ConvexStage::LpSolver::kGlpk));

// Two LPs with interleaved columns (x0, y0, x1, y1) and no row coupling them:
//   min x0 + 2 x1, x0 + x1 >= 1, x in [0, 1]^2      -> x = (1, 0), objective 1;
//   min -y0, y0 - y1 <= 2, y0 >= 0, y1 in [0, 3]     -> y0 = 5, objective -5.
internal::SparseLp TwoBlockLp() {
  internal::SparseLp lp;
  const double inf = std::numeric_limits<double>::infinity();
  lp.objective = Eigen::Vector4d(1, -1, 2, 0);
  lp.col_lower = Eigen::Vector4d(0, 0, 0, 0);
  lp.col_upper = Eigen::Vector4d(1, inf, 1, 3);
  const int rx = lp.AddRow(1, inf), ry = lp.AddRow(-inf, 2);
  lp.Add(ry, 1, 1), lp.Add(rx, 0, 1), lp.Add(ry, 3, -1), lp.Add(rx, 2, 1);
  return lp;
}

TEST_P(ConvexStageBothSolvers, BlockDiagonalLpIsSolvedBlockByBlock) {
  internal::SparseLp lp = TwoBlockLp();
  int blocks = 0;
  EXPECT_EQ(internal::SparseLpBlocks(lp, &blocks), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_EQ(blocks, 2);
  const auto solver = GetParam() == ConvexStage::LpSolver::kGlpk ? internal::SparseLpSolver::kGlpk : internal::SparseLpSolver::kClp;
  const internal::SparseLpResult r = internal::SolveSparseLp(lp, solver);
  ASSERT_EQ(r.status, internal::SparseLpStatus::kOptimal);
  EXPECT_NEAR(r.objective, -4.0, 1e-9);
  ASSERT_EQ(r.x.size(), 4);
  EXPECT_NEAR(r.x(0), 1.0, 1e-9);
  EXPECT_NEAR(r.x(1), 5.0, 1e-9);
  EXPECT_NEAR(r.x(2), 0.0, 1e-9);
  EXPECT_NEAR(r.x(3), 3.0, 1e-9);
  // A coupling row y1 <= x1 makes it one block with another optimum: y0 <= 2 + x1, and each unit
  // of x1 costs 2 for 1 of y0, so the optimum is -1 (x = (1, 0), y0 = 2, or x = (0, 1), y0 = 3).
  const int c = lp.AddRow(-std::numeric_limits<double>::infinity(), 0.0);
  lp.Add(c, 3, 1), lp.Add(c, 2, -1);
  EXPECT_EQ(internal::SparseLpBlocks(lp, &blocks), (std::vector<int>{0, 0, 0, 0}));
  const internal::SparseLpResult coupled = internal::SolveSparseLp(lp, solver);
  ASSERT_EQ(coupled.status, internal::SparseLpStatus::kOptimal);
  EXPECT_NEAR(coupled.objective, -1.0, 1e-9);
}

TEST_P(ConvexStageBothSolvers, OneInfeasibleOrUnboundedBlockDecidesTheLp) {
  const auto solver = GetParam() == ConvexStage::LpSolver::kGlpk ? internal::SparseLpSolver::kGlpk : internal::SparseLpSolver::kClp;
  internal::SparseLp infeasible = TwoBlockLp();
  infeasible.row_lower[1] = 5.0, infeasible.row_upper[1] = 6.0;  // y0 - y1 >= 5,
  infeasible.col_upper(1) = 1.0;                                   // but y0 <= 1 and y1 >= 0
  EXPECT_EQ(internal::SolveSparseLp(infeasible, solver).status, internal::SparseLpStatus::kInfeasible);
  internal::SparseLp unbounded = TwoBlockLp();
  unbounded.row_upper[1] = std::numeric_limits<double>::infinity();  // y0 grows without bound
  EXPECT_EQ(internal::SolveSparseLp(unbounded, solver).status, internal::SparseLpStatus::kUnbounded);
  // An empty row asking 0 >= 1 is infeasible whatever the blocks.
  internal::SparseLp empty_row = TwoBlockLp();
  empty_row.AddRow(1.0, 2.0);
  EXPECT_EQ(internal::SolveSparseLp(empty_row, solver).status, internal::SparseLpStatus::kInfeasible);
}

// Three blocks of 10 columns x in [0, 10]: min sum c_i x_i, sum x >= 5 + b, x_i - x_{i+1} <= 1.
internal::SparseLp ThreeBlockLp() {
  internal::SparseLp lp;
  const double inf = std::numeric_limits<double>::infinity();
  lp.objective = Eigen::VectorXd(30);
  lp.col_lower = Eigen::VectorXd::Zero(30);
  lp.col_upper = Eigen::VectorXd::Constant(30, 10.0);
  for (int b = 0; b < 3; ++b) {
    const int sum = lp.AddRow(5.0 + b, inf);
    for (int i = 0; i < 10; ++i) {
      lp.objective(10 * b + i) = 1.0 + (7 * i + b) % 5;
      lp.Add(sum, 10 * b + i, 1.0);
      if (i + 1 < 10) {
        const int r = lp.AddRow(-inf, 1.0);
        lp.Add(r, 10 * b + i, 1.0), lp.Add(r, 10 * b + i + 1, -1.0);
      }
    }
  }
  return lp;
}

TEST_P(ConvexStageBothSolvers, CachedAndWarmStartedBlocksGiveTheColdAnswers) {
  const auto solver = GetParam() == ConvexStage::LpSolver::kGlpk ? internal::SparseLpSolver::kGlpk : internal::SparseLpSolver::kClp;
  const double inf = std::numeric_limits<double>::infinity();
  internal::SparseLpCache cache;
  auto expect_same = [&](const internal::SparseLp& lp) {
    const internal::SparseLpResult cold = internal::SolveSparseLp(lp, solver);
    const internal::SparseLpResult cached = internal::SolveSparseLp(lp, solver, &cache);
    ASSERT_EQ(cached.status, cold.status);
    if (cold.status != internal::SparseLpStatus::kOptimal) return;
    EXPECT_NEAR(cached.objective, cold.objective, 1e-9);
    ASSERT_EQ(cached.x.size(), lp.cols());
    for (int j = 0; j < lp.cols(); ++j) {  // the cached / warm-started x is feasible
      EXPECT_GE(cached.x(j), lp.col_lower(j) - 1e-9);
      EXPECT_LE(cached.x(j), lp.col_upper(j) + 1e-9);
    }
    Eigen::VectorXd ax = Eigen::VectorXd::Zero(lp.rows());
    for (std::size_t k = 0; k < lp.entry_value.size(); ++k) ax(lp.entry_row[k]) += lp.entry_value[k] * cached.x(lp.entry_col[k]);
    for (int i = 0; i < lp.rows(); ++i) {
      EXPECT_GE(ax(i), lp.row_lower[i] - 1e-9);
      EXPECT_LE(ax(i), lp.row_upper[i] + 1e-9);
    }
  };
  const internal::SparseLp base = ThreeBlockLp();
  expect_same(base);
  EXPECT_EQ(cache.solves(), 3);
  EXPECT_EQ(cache.hits(), 0);
  // Rows added to block 1 (x_10 >= 3, x_12 + x_13 >= 4): blocks 0 and 2 are hits, block 1 is
  // solved again (warm-started from its basis under CLP) with the cold optimum.
  internal::SparseLp more = base;
  const int r1 = more.AddRow(3.0, inf);
  more.Add(r1, 10, 1.0);
  const int r2 = more.AddRow(4.0, inf);
  more.Add(r2, 12, 1.0), more.Add(r2, 13, 1.0);
  expect_same(more);
  EXPECT_EQ(cache.solves(), 4);
  EXPECT_EQ(cache.hits(), 2);
  if (solver == internal::SparseLpSolver::kClp) EXPECT_EQ(cache.warm_starts(), 1);
  // The base again: all hits.
  expect_same(base);
  EXPECT_EQ(cache.solves(), 4);
  EXPECT_EQ(cache.hits(), 5);
  // Block 2 made infeasible (x_29 >= 11 > its upper bound by way of a row): infeasible, as cold.
  internal::SparseLp bad = more;
  const int r3 = bad.AddRow(11.0, inf);
  bad.Add(r3, 29, 1.0);
  expect_same(bad);
  // Block 2 is now tried first, so the same LP is decided by one (cached) block.
  const int hits = cache.hits();
  EXPECT_EQ(internal::SolveSparseLp(bad, solver, &cache).status, internal::SparseLpStatus::kInfeasible);
  EXPECT_EQ(cache.hits(), hits + 1);
}

TEST(ConvexStage, InitialBeliefOutsideCellZeroNamesCellZero) {
  const Problem pb = SpecFromText(kLine);
  ConvexStage stage(pb);
  const ConvexStage::Result r = stage.SolveWithDurations(Path({{Node(pb, "near")}, {}}), {1, 1}, {});
  EXPECT_EQ(r.status, ConvexStage::Status::kInfeasible);
  EXPECT_EQ(r.failed_cell, 0);
}

TEST(ConvexStage, RejectsMalformedInput) {
  const Problem pb = SpecFromText(kLine);
  ConvexStage stage(pb);
  EXPECT_THROW(stage.Solve(AbstractPath{}, {}), std::invalid_argument);
  EXPECT_THROW(stage.Solve(Path({{}}, 3), {}), std::invalid_argument);
  ConvexStage::Options bad;
  bad.max_steps_per_cell = 0;
  EXPECT_THROW(stage.Solve(Path({{}}), bad), std::invalid_argument);
  EXPECT_THROW(stage.SolveWithDurations(Path({{}, {}}), {1}, {}), std::invalid_argument);
}

// State-dependent noise whose sensor is poor at the start: the first round's covariances along
// the initial mean held still are too wide for cell a, so without a fallback the stage finds
// no LP; the round from the proven noise floor gives a mean path, and the rounds along it (the
// largest back-off over them, at the same durations) give a plan that verifies.
TEST(ConvexStage, StateDependentNoiseFallsBackToTheNoiseFloor) {
  const Problem pb = LoadSpec(SourcePath("tests/data/specs/closed_loop_blind_start.yaml"));
  ASSERT_TRUE(pb.system.noise.state_dependent());
  const AbstractPath path = Path({{}, {}, {Node(pb, "a")}, {}, {Node(pb, "b")}}, 1);
  ConvexStage::Options o;
  o.time_budget = 30;
  o.noise_floor_first = false;
  const ConvexStage::Result without = ConvexStage(pb).Solve(path, o);
  EXPECT_NE(without.status, ConvexStage::Status::kFeasible) << without.message;
  o.noise_floor_first = true;
  const ConvexStage::Result with = ConvexStage(pb).Solve(path, o);
  ASSERT_EQ(with.status, ConvexStage::Status::kFeasible) << with.message;
  ASSERT_TRUE(with.plan);
  const VerifyResult v = VerifyPlan(pb, *with.plan);
  EXPECT_TRUE(v.valid) << v.message;
  EXPECT_GE(with.noise_rounds, 2);
}

// The state-dependent iteration on the beacon example (benchmarks/specs/search_beacon_smooth.yaml:
// a smooth field, variance 0.0004 at (5, 1.5), about 0.5 far away): the first round's
// covariances are those of the initial mean held still, and the plan verifies only after
// rounds along the LP's own means, where the iteration settles.
class ConvexStageBeacon : public ::testing::TestWithParam<const char*> {};

TEST_P(ConvexStageBeacon, StateDependentIterationConvergesToAVerifiedPlan) {
  const Problem pb = LoadSpec(SourcePath(GetParam()));
  ASSERT_TRUE(pb.system.noise.state_dependent());
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.time_limit = 20;
  so.rrt_first_samples = 0;  // --stage convex_first: the path the convex stage gets
  const Synthesizer::Result r = Synthesizer(pb, so).Solve();
  ASSERT_TRUE(r.success()) << r.message;
  ASSERT_EQ(r.statistics.stage, "convex") << r.message;
  ASSERT_TRUE(r.path);
  ConvexStage::Options o;
  o.time_budget = 20;
  const ConvexStage::Result res = ConvexStage(pb).Solve(*r.path, o);
  ASSERT_EQ(res.status, ConvexStage::Status::kFeasible) << res.message;
  EXPECT_GE(res.noise_rounds, 2) << "solved without iterating: not a test of the iteration";
  EXPECT_LE(res.noise_rounds, o.noise_rounds);
  const VerifyResult v = VerifyPlan(pb, *res.plan);
  EXPECT_TRUE(v.valid) << v.message;
  // With one round the covariances are those along the initial mean: that plan fails.
  o.noise_rounds = 1;
  const ConvexStage::Result one = ConvexStage(pb).Solve(*r.path, o);
  EXPECT_NE(one.status, ConvexStage::Status::kFeasible) << one.message;
}

INSTANTIATE_TEST_SUITE_P(Examples, ConvexStageBeacon, ::testing::Values("benchmarks/specs/search_beacon_smooth.yaml"));

// The portfolio on the example suite: every plan passes VerifyPlan and says its stage.
class PortfolioOnExamples : public ::testing::TestWithParam<const char*> {};

TEST_P(PortfolioOnExamples, PlanVerifiesAndNamesItsStage) {
  const Problem pb = LoadSpec(SourcePath(std::string("specs/examples/") + GetParam() + ".yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.time_limit = 20;
  o.rrt_first_samples = 0;  // the convex stage first, no Sparse-RRT slice before it
  Synthesizer synth(pb, o);
  const Synthesizer::Result r = synth.Solve();
  ASSERT_TRUE(r.success()) << r.message;
  ASSERT_TRUE(r.plan);
  const VerifyResult v = VerifyPlan(pb, *r.plan);
  EXPECT_TRUE(v.valid) << v.message;
  EXPECT_TRUE(r.statistics.stage == "convex" || r.statistics.stage == "sparse_rrt");
  EXPECT_EQ(r.ToPlanFile(pb).stats.stage, r.statistics.stage);
  // With constant noise the convex stage solves these.
  if (!pb.system.noise.state_dependent()) EXPECT_EQ(r.statistics.stage, "convex");
}

INSTANTIATE_TEST_SUITE_P(Examples, PortfolioOnExamples,
                         ::testing::Values("reach_avoid", "narrow_passage", "door_puzzle", "stepping_stones",
                                           "either_or", "reach_avoid_active"));

TEST(Portfolio, DefaultPortfolioPlansVerify) {
  for (const char* name : {"reach_avoid", "door_puzzle", "narrow_passage_active"}) {
    const Problem pb = LoadSpec(SourcePath(std::string("specs/examples/") + name + ".yaml"));
    Synthesizer synth(pb, Synthesizer::Options::FromProblem(pb));
    const Synthesizer::Result r = synth.Solve();
    ASSERT_TRUE(r.success()) << name << ": " << r.message;
    EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid) << name;
    EXPECT_FALSE(r.statistics.stage.empty()) << name;
  }
}

TEST(Portfolio, SparseRrtOnlyStillWorks) {
  const Problem pb = LoadSpec(SourcePath("specs/examples/reach_avoid.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.convex_stage = false;
  Synthesizer synth(pb, o);
  const Synthesizer::Result r = synth.Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.statistics.stage, "sparse_rrt");
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
}

// Under `chance: closed_loop` the convex stage checks its atoms on S + D and keeps the executed
// input u + F e inside its bounds with the back-off q sqrt(H_r F D F' H_r'): its plan verifies
// (the verifier applies exactly those rules) and the result carries F and D. (Before, its
// plans used the inputs' full range and failed verification on the input back-off.) Examples
// with constant noise under closed_loop: a finite task and a loop.
class ConvexStageClosedLoop : public ::testing::TestWithParam<const char*> {};

TEST_P(ConvexStageClosedLoop, PlanVerifiesAndCarriesFAndD) {
  std::ifstream in(SourcePath(std::string("specs/examples/") + GetParam() + ".yaml"));
  std::stringstream text;
  text << in.rdbuf() << "\nexecution: {chance: closed_loop}\n";
  const Problem pb = SpecFromText(text.str());
  ASSERT_TRUE(pb.execution.closed_loop());
  ASSERT_FALSE(pb.system.noise.state_dependent());
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.time_limit = 20;
  o.rrt_first_samples = 0;  // --stage convex_first
  Synthesizer synth(pb, o);
  const Synthesizer::Result r = synth.Solve();
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.statistics.stage, "convex") << r.message;
  const VerifyResult v = VerifyPlan(pb, *r.plan);
  EXPECT_TRUE(v.valid) << v.message;
  ASSERT_TRUE(r.plan->feedback_gain.has_value());
  ASSERT_EQ(r.plan->estimates.size(), r.plan->beliefs.size());
  const PlanFile file = r.ToPlanFile(pb);
  ASSERT_TRUE(file.plan);
  EXPECT_TRUE(file.plan->feedback_gain.has_value());
  EXPECT_EQ(file.plan->estimates.size(), r.plan->beliefs.size());
  // The executed inputs keep their bounds with the back-off of D (D[0] = 0: step 0 may use the
  // full range, later steps may not).
  const ChanceModel model(pb);
  double largest_backoff = 0.0, largest_input = 0.0;
  for (int k = 0; k < r.plan->steps(); ++k) {
    EXPECT_TRUE(model.InputsHold(r.plan->inputs[k], r.plan->estimates[k])) << "step " << k;
    largest_backoff = std::max(largest_backoff, model.InputBackoff(r.plan->estimates[k]).maxCoeff());
    if (k >= 1) largest_input = std::max(largest_input, r.plan->inputs[k].cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest_backoff, 1e-3);
  EXPECT_LT(largest_input, 1.0 - 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Examples, ConvexStageClosedLoop, ::testing::Values("reach_avoid", "door_puzzle"));

}  // namespace
}  // namespace idprtl
