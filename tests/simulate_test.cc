// Closed-loop Monte Carlo execution of plans: tiny noise follows the plan, a 1-D system matches
// its closed-form probabilities, results do not depend on the thread count, bad input is
// rejected.
#include "idprtl/simulate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "idprtl/abstract_path.h"
#include "idprtl/belief.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::SpecFromText;

Eigen::VectorXd V(double x) { return Eigen::VectorXd::Constant(1, x); }

Plan ScalarPlan(const std::vector<double>& inputs, std::optional<int> loop) {
  Plan p;
  for (double u : inputs) p.inputs.push_back(V(u));
  p.loop_start = loop;
  return p;
}

// A scalar integrator that ramps to x = 3 and hovers there, with almost no noise.
const char* kTinyNoiseSpec = R"(
name: tiny
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[1e-12]]
  noise: [[1e-10]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0], covariance: [[1e-12]]}
predicates:
  safe: {h: [1], a: 4}
  goal: {box: {x0: [2.5, 3.5]}}
formula: "G safe & F G goal"
)";

// A scalar integrator with real noise: x' = x + u + w, y = x + v.
const char* kScalarSpec = R"(
name: scalar
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0.01]]
  noise: [[0.04]]
  input_bounds: {lower: [-100], upper: [100]}
  state_bounds: {lower: [-100], upper: [100]}
initial: {mean: [0], covariance: [[0.09]]}
eps: 0.1
predicates:
  low: {h: [1], a: 0.6}
formula: "F G low"
)";

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(Proportion, WilsonIntervalMatchesTheFormula) {
  Proportion p = Proportion::Wilson(8, 10);
  EXPECT_EQ(p.successes, 8);
  EXPECT_DOUBLE_EQ(p.fraction(), 0.8);
  EXPECT_NEAR(p.low, 0.4901624715366418, 1e-12);
  EXPECT_NEAR(p.high, 0.9433178485456248, 1e-12);
  Proportion none = Proportion::Wilson(0, 10);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 0.2775327998628892, 1e-12);
}

TEST(Simulate, TinyNoiseRunsStayOnTheNominalPlanAndAlwaysSucceed) {
  Problem pb = SpecFromText(kTinyNoiseSpec);
  Plan plan = ScalarPlan({1, 1, 1, 0}, 3);
  SimulateOptions opt;
  opt.runs = 200;
  opt.laps = 5;
  SimulationResult r = Simulate(pb, plan, opt);
  EXPECT_TRUE(r.nominal_valid) << r.nominal_message;
  EXPECT_EQ(r.positions, 3 + 5);
  EXPECT_EQ(r.loop_position, 7);
  EXPECT_EQ(r.on_belief.successes, 200);
  EXPECT_EQ(r.on_true.successes, 200);
  ASSERT_EQ(r.conjuncts.size(), 2u);
  EXPECT_EQ(r.conjuncts[0].formula, "G safe");
  EXPECT_EQ(r.conjuncts[1].formula, "F G goal");
  for (const ConjunctFigures& c : r.conjuncts) {
    EXPECT_EQ(c.on_true.successes, 200) << c.formula;
    EXPECT_EQ(c.on_belief.successes, 200) << c.formula;
  }
  ASSERT_EQ(r.sample_paths.size(), 30u);
  const double nominal[] = {0, 1, 2, 3, 3, 3, 3, 3};
  for (const auto& path : r.sample_paths) {
    ASSERT_EQ(path.size(), 8u);
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(path[k](0), nominal[k], 1e-3) << "position " << k;
  }
  // The witness needs safe everywhere and the goal's faces from step 3 on.
  ASSERT_FALSE(r.literals.empty());
  for (const LiteralFigures& l : r.literals) {
    EXPECT_EQ(l.on_true.successes, l.on_true.trials) << l.name;
    EXPECT_EQ(l.on_belief.successes, l.on_belief.trials) << l.name;
  }
  int goal_positions = 0, safe_positions = 0;
  for (const RequiredLiteral& q : r.required) {
    const std::string& name = pb.atoms[q.literal.atom].name;
    if (name == "safe") ++safe_positions;
    if (name.rfind("goal", 0) == 0) {
      ++goal_positions;
      EXPECT_GE(q.position, 3);
    }
  }
  EXPECT_EQ(safe_positions, 8);
  EXPECT_EQ(goal_positions, 2 * 5);  // both faces at positions 3..7
}

// Exact mean and covariance of (true x, filtered m) after each step of the scalar system
// under the controller u = u_nom + K (m - m_nom): a linear Gaussian recursion.
struct Exact {
  double p_true, p_belief;
};
Exact ScalarClosedForm(double K, int laps) {
  const double r = 0.01, W = 0.04, a = 0.6, q = ChanceQuantile(0.1);
  Eigen::Vector2d mu(0.0, 0.0);
  Eigen::Matrix2d Sigma;
  Sigma << 0.09, 0.0, 0.0, 0.0;  // x0 ~ N(0, 0.09); the filter starts at the mean
  double S = 0.09;               // filter covariance (deterministic: W is constant)
  for (int k = 0; k < laps; ++k) {
    const double u_nom = k == 0 ? 0.5 : 0.0, m_nom = k == 0 ? 0.0 : 0.5;
    const double d = u_nom - K * m_nom;
    const double G = S + r, g = G / (G + W);
    S = (1.0 - g) * G;
    Eigen::Matrix2d F, N;
    F << 1.0, K, g, (1.0 - g) * (1.0 + K) + g * K;
    N << 1.0, 0.0, g, g;
    mu = F * mu + Eigen::Vector2d(d, d);
    Sigma = F * Sigma * F.transpose() + N * Eigen::Vector2d(r, W).asDiagonal() * N.transpose();
  }
  // F G low with the last position repeating holds iff low holds at the last position.
  return {Phi((a - mu(0)) / std::sqrt(Sigma(0, 0))),
          Phi((a - q * std::sqrt(S) - mu(1)) / std::sqrt(Sigma(1, 1)))};
}

void ExpectClosedForm(bool feedback) {
  Problem pb = SpecFromText(kScalarSpec);
  Plan plan = ScalarPlan({0.5, 0.0}, 1);
  SimulateOptions opt;
  opt.runs = 20000;
  opt.laps = 6;
  // A 95% interval misses the truth for one seed in twenty; this fixed seed is not such a
  // one (over seeds 1..16 the z-scores of both fractions were within 2.6).
  opt.seed = 5;
  opt.feedback = feedback;
  SimulationResult r = Simulate(pb, plan, opt);
  ASSERT_EQ(r.positions, 7);
  const double K = feedback ? -2.0 / (1.0 + std::sqrt(5.0)) : 0.0;
  EXPECT_NEAR(r.gain(0, 0), K, 1e-9);
  Exact e = ScalarClosedForm(K, 6);
  // Non-trivial probabilities, so that a wrong noise level or filter shows.
  EXPECT_GT(e.p_true, 0.6);
  EXPECT_LT(e.p_true, 0.95);
  EXPECT_GT(e.p_belief, 0.05);
  EXPECT_LT(e.p_belief, 0.6);
  EXPECT_TRUE(r.conjuncts.empty());  // the root F G low is no conjunction
  EXPECT_LE(r.on_true.low, e.p_true) << "measured " << r.on_true.fraction();
  EXPECT_GE(r.on_true.high, e.p_true) << "measured " << r.on_true.fraction();
  EXPECT_LE(r.on_belief.low, e.p_belief) << "measured " << r.on_belief.fraction();
  EXPECT_GE(r.on_belief.high, e.p_belief) << "measured " << r.on_belief.fraction();
  // The nominal plan itself fails (its settled belief 0.5 + q * 0.125 is not below 0.6), so
  // the required literals are those holding on the nominal run: `low` at position 0 only,
  // where the true state satisfies it with probability Phi(0.6 / 0.3).
  EXPECT_FALSE(r.nominal_valid);
  EXPECT_EQ(r.required_source,
            "the formula fails on the nominal run: every formula literal where it holds there");
  ASSERT_EQ(r.required.size(), 1u);
  EXPECT_EQ(r.required[0].position, 0);
  ASSERT_EQ(r.literals.size(), 1u);
  EXPECT_EQ(r.literals[0].name, "low");
  EXPECT_LE(r.literals[0].on_true.low, Phi(2.0));
  EXPECT_GE(r.literals[0].on_true.high, Phi(2.0));
  EXPECT_EQ(r.literals[0].on_belief.successes, 20000);  // the filter starts at the mean
  EXPECT_DOUBLE_EQ(r.literals[0].target, 0.9);
}

TEST(Simulate, ScalarFractionsAgreeWithClosedFormWithFeedback) { ExpectClosedForm(true); }
TEST(Simulate, ScalarFractionsAgreeWithClosedFormOpenLoop) { ExpectClosedForm(false); }

Problem Quadrotor() { return LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml")); }
Plan QuadrotorPlan() {
  return *ReadPlanFile(SourcePath("specs/plans/quadrotor_inspection_both.json")).plan;
}

TEST(Simulate, SameSeedGivesTheSameReportWithOneAndTwoThreads) {
  Problem pb = Quadrotor();
  Plan plan = QuadrotorPlan();
  SimulateOptions opt;
  opt.runs = 120;
  opt.seed = 7;
  opt.threads = 1;
  SimulationResult one = Simulate(pb, plan, opt);
  opt.threads = 2;
  SimulationResult two = Simulate(pb, plan, opt);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  EXPECT_EQ(one.ToJson(pb, false), two.ToJson(pb, false));
  EXPECT_EQ(one.run_on_true, two.run_on_true);
  ASSERT_EQ(one.sample_paths.size(), two.sample_paths.size());
  for (size_t i = 0; i < one.sample_paths.size(); ++i)
    for (size_t k = 0; k < one.sample_paths[i].size(); ++k)
      ASSERT_EQ(one.sample_paths[i][k], two.sample_paths[i][k]) << "run " << i << " pos " << k;
  // Another seed gives other runs.
  opt.seed = 8;
  SimulationResult other = Simulate(pb, plan, opt);
  EXPECT_NE(one.sample_paths[0][1], other.sample_paths[0][1]);
}

// A state-dependent noise diagonal: the engine evaluates it with the interval module's point
// evaluator, and with muParser where an expression is outside that evaluator (here `sin`). Both
// give W = 0.04 exactly, so the flights are the same run for run; and a variance that turns
// negative at a true state is the spec's error naming the expression's key and the state.
std::string ScalarWithNoise(const std::string& noise) {
  std::string spec = kScalarSpec;
  const std::string constant = "noise: [[0.04]]";
  spec.replace(spec.find(constant), constant.size(), "noise: {diagonal: [\"" + noise + "\"]}");
  return spec;
}

TEST(Simulate, StateDependentNoiseIsTheSameByEitherEvaluatorAndANegativeVarianceIsTheSpecsError) {
  const Plan plan = ScalarPlan({0.5, 0.0}, 1);
  SimulateOptions opt;
  opt.runs = 300;
  opt.laps = 4;
  opt.seed = 3;
  const Problem fast = SpecFromText(ScalarWithNoise("0.04 + 0 * x0^2"));
  const Problem parsed = SpecFromText(ScalarWithNoise("0.04 + 0 * sin(x0)"));
  const Problem constant = SpecFromText(kScalarSpec);
  ASSERT_TRUE(fast.system.noise.state_dependent());
  const SimulationResult a = Simulate(fast, plan, opt), b = Simulate(parsed, plan, opt), c = Simulate(constant, plan, opt);
  EXPECT_EQ(a.run_on_true, b.run_on_true);
  EXPECT_EQ(a.run_on_true, c.run_on_true);
  EXPECT_EQ(a.on_true.successes, c.on_true.successes);
  EXPECT_EQ(a.on_belief.successes, c.on_belief.successes);
  EXPECT_GT(a.on_true.successes, 0);
  EXPECT_LT(a.on_true.successes, opt.runs);
  // Positive at the plan's means (0 and 0.5), negative below x0 = -0.2 (the initial sd is 0.3).
  const Problem negative = SpecFromText(ScalarWithNoise("x0 + 0.2"));
  std::string error;
  try {
    Simulate(negative, plan, opt);
  } catch (const SpecError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("system.noise.diagonal[0]: expression 'x0 + 0.2' gives variance -"), std::string::npos) << error;
  EXPECT_NE(error.find("at state (x0="), std::string::npos) << error;
}

// SimulateOptions::first_lap_too: the first lap's task success from the same runs is exactly
// what a batch with laps = 1 and the same seed gives (the statistical certificate flew that
// second batch before).
TEST(Simulate, FirstLapFigureFromTheSameRunsEqualsAOneLapBatch) {
  Problem pb = Quadrotor();
  Plan plan = QuadrotorPlan();
  SimulateOptions opt;
  opt.runs = 150;
  opt.seed = 11;
  opt.first_lap_too = true;
  opt.laps = 3;
  const SimulationResult all = Simulate(pb, plan, opt);
  ASSERT_EQ(all.laps, 3);
  ASSERT_TRUE(all.on_true_first_lap.has_value());
  opt.first_lap_too = false;
  opt.laps = 1;
  const SimulationResult one = Simulate(pb, plan, opt);
  EXPECT_FALSE(one.on_true_first_lap.has_value());
  EXPECT_EQ(all.on_true_first_lap->successes, one.on_true.successes);
  EXPECT_EQ(all.on_true_first_lap->trials, one.on_true.trials);
  EXPECT_EQ(all.on_true.trials, one.on_true.trials);
}

TEST(Simulate, QuadrotorWitnessNeedsOneLineFacePerPositionAndHomeAtTheEnd) {
  Problem pb = Quadrotor();
  Plan plan = QuadrotorPlan();
  SimulateOptions opt;
  opt.runs = 20;
  SimulationResult r = Simulate(pb, plan, opt);
  EXPECT_TRUE(r.nominal_valid) << r.nominal_message;
  EXPECT_EQ(r.required_source, "a witness of the formula on the nominal MLO run");
  ASSERT_TRUE(r.loop_position.has_value());
  EXPECT_GE(r.laps, 1);  // the hover covariance has settled before the loop
  EXPECT_EQ(*r.loop_position, 247 + r.laps - 1);
  std::vector<int> line_faces(r.positions, 0);
  bool pole1 = false, pole2 = false, home_at_end = false;
  for (const RequiredLiteral& q : r.required) {
    const std::string name = pb.atoms[q.literal.atom].name;
    if (name.rfind("line.", 0) == 0) {
      EXPECT_TRUE(q.literal.negated) << name;
      ++line_faces[q.position];
    }
    pole1 |= name.rfind("pole1.", 0) == 0;
    pole2 |= name.rfind("pole2.", 0) == 0;
    home_at_end |= name.rfind("home.", 0) == 0 && q.position == r.positions - 1;
  }
  for (int pos = 0; pos < r.positions; ++pos) EXPECT_EQ(line_faces[pos], 1) << pos;
  EXPECT_TRUE(pole1);
  EXPECT_TRUE(pole2);
  EXPECT_TRUE(home_at_end);
}

TEST(RequiredLiterals, PlanCellsGiveTheirAtomsPerPosition) {
  Problem pb = SpecFromText(kTinyNoiseSpec);
  Plan plan = ScalarPlan({1, 1, 1, 0}, 3);
  plan.cells = {0, 0, 0, 1, 1};
  std::vector<std::vector<std::string>> cells = {{"safe"}, {"safe", "goal.x0.lo", "!nothing"}};
  std::vector<Belief> run = SimulatePlan(pb, plan.inputs);
  run.pop_back();  // one lap: positions 0..3
  std::string source;
  auto req = RequiredLiterals(pb, plan, cells, run, 3, &source);
  EXPECT_EQ(source, "the literals of the plan's discrete-path cells");
  ASSERT_EQ(req.size(), 5u);  // safe at 0..3, goal.x0.lo at 3 ("!nothing" is no literal)
  int goal = 0;
  for (const auto& q : req)
    if (pb.atoms[q.literal.atom].name == "goal.x0.lo") goal += q.position == 3;
  EXPECT_EQ(goal, 1);
}

// The solver's cells name subformulas (`!line`, `pole1`): the required pairs are then the
// plan's own certificate, each cell's literals at the positions the plan gives it (one face of
// the line's complement, the more robust one, everywhere; pole1's six faces where the plan's
// cell is the pole1 cell, and nowhere else).
TEST(RequiredLiterals, PlanCellsNamingSubformulasGiveTheirLiteralsWhereThePlanSays) {
  Problem pb = Quadrotor();
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.seed = 0;
  const Synthesizer::Result solved = Synthesizer(pb, so).Solve();
  ASSERT_EQ(solved.status, Synthesizer::Status::kFeasible) << solved.message;
  const Plan& plan = *solved.plan;
  ASSERT_EQ(static_cast<int>(plan.cells.size()), plan.steps() + 1);
  std::vector<std::vector<std::string>> cells;
  for (const auto& cell : solved.path->required) cells.push_back(CellNames(pb, cell));
  int pole1_cell = -1;
  for (size_t c = 0; c < cells.size(); ++c)
    for (const std::string& name : cells[c])
      if (name == "pole1") pole1_cell = static_cast<int>(c);
  ASSERT_GE(pole1_cell, 0);
  SimulateOptions opt;
  opt.runs = 20;
  SimulationResult r = Simulate(pb, plan, opt, cells);
  EXPECT_EQ(r.required_source, "the literals of the plan's discrete-path cells");
  std::vector<int> line_faces(r.positions, 0), pole1_faces(r.positions, 0);
  for (const RequiredLiteral& q : r.required) {
    const std::string name = pb.atoms[q.literal.atom].name;
    if (name.rfind("line.", 0) == 0) ++line_faces[q.position];
    if (name.rfind("pole1.", 0) == 0) ++pole1_faces[q.position];
  }
  int pole1_positions = 0;
  for (int pos = 0; pos < r.positions; ++pos) {
    EXPECT_EQ(line_faces[pos], 1) << pos;
    const int step = std::min(pos, plan.steps());
    const bool in_pole1 = plan.cells[step] == pole1_cell;
    EXPECT_EQ(pole1_faces[pos], in_pole1 ? 6 : 0) << pos;
    pole1_positions += in_pole1;
  }
  EXPECT_GE(pole1_positions, 1);
}

// Every certified pair: each literal of each atom wherever the nominal belief certifies it.
// The tiny ramp certifies 3 literals at each of its 8 positions (safe; goal's upper face; its
// lower face's negation on the ramp, the face itself at the hover), and all hold when flown.
TEST(Simulate, CountsEveryCertifiedPair) {
  Problem pb = SpecFromText(kTinyNoiseSpec);
  Plan plan = ScalarPlan({1, 1, 1, 0}, 3);
  SimulateOptions opt;
  opt.runs = 100;
  opt.laps = 5;
  SimulationResult r = Simulate(pb, plan, opt);
  ASSERT_EQ(r.positions, 8);
  EXPECT_EQ(r.certified_pairs, 24);
  EXPECT_EQ(r.certified_below_3se, 0);
  EXPECT_EQ(r.certified_below_090, 0);
  EXPECT_DOUBLE_EQ(r.certified_worst_fraction, 1.0);
  // The MLO quadrotor plan (the issue's finding): thousands of certified pairs, hundreds of
  // them far below their chance when flown.
  Problem quad = Quadrotor();
  opt.runs = 200;
  opt.laps.reset();
  SimulationResult q = Simulate(quad, QuadrotorPlan(), opt);
  EXPECT_GT(q.certified_pairs, 5000);
  EXPECT_GT(q.certified_below_090, 100);
  EXPECT_LT(q.certified_worst_fraction, 0.8);
  EXPECT_FALSE(q.certified_worst_literal.empty());
}

TEST(Simulate, PlanThatDoesNotFitTheSpecIsRejectedWithItsKey) {
  Problem pb = SpecFromText(kTinyNoiseSpec);
  Plan plan = ScalarPlan({1, 1}, std::nullopt);
  plan.inputs[1] = Eigen::VectorXd::Zero(2);
  SimulateOptions opt;
  opt.plan_source = "plan.json";
  try {
    Simulate(pb, plan, opt);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "plan.json: plan.inputs[1]: expected 1 inputs (the spec's), got 2");
  }
  plan = ScalarPlan({1, 1}, 2);
  try {
    Simulate(pb, plan, opt);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "plan.json: plan.loop_start: 2 is out of range (the plan has 2 steps)");
  }
}

TEST(Simulate, InvalidOptionsAreRejected) {
  Problem pb = SpecFromText(kTinyNoiseSpec);
  SimulateOptions opt;
  opt.runs = 0;
  std::string why;
  EXPECT_FALSE(opt.IsValid(&why));
  EXPECT_EQ(why, "runs: must be at least 1, got 0");
  try {
    Simulate(pb, ScalarPlan({1}, std::nullopt), opt);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "simulate: --runs: must be at least 1, got 0");
  }
}

TEST(Simulate, PlanWithoutLoopUsesTheFiniteSemantics) {
  // G safe cannot hold on a finite run: both fractions are 0, F goal alone would be 1.
  Problem pb = SpecFromText(kTinyNoiseSpec);
  SimulateOptions opt;
  opt.runs = 10;
  SimulationResult r = Simulate(pb, ScalarPlan({1, 1, 1}, std::nullopt), opt);
  EXPECT_EQ(r.positions, 4);
  EXPECT_EQ(r.laps, 0);
  EXPECT_FALSE(r.loop_position.has_value());
  EXPECT_EQ(r.on_true.successes, 0);
  EXPECT_EQ(r.on_belief.successes, 0);
  EXPECT_FALSE(r.nominal_valid);
}

TEST(Simulate, PolytopeInputsAreProjectedOntoTheAdmissibleSet) {
  // |u| <= 0.2 as a polytope; the nominal input 0.2 plus feedback must stay admissible, and
  // the true state can then never pass 0.2 * steps + noise.
  Problem pb = SpecFromText(R"(
name: poly
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0.0001]]
  noise: [[0.0001]]
  input_bounds: {H: [[1], [-1]], c: [0.2, 0.2]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0], covariance: [[1]]}
predicates:
  low: {h: [1], a: 100}
formula: "G low"
)");
  SimulateOptions opt;
  opt.runs = 50;
  opt.laps = 3;
  SimulationResult r = Simulate(pb, ScalarPlan({0.2, 0.0}, 1), opt);
  // The initial state is off by about 1 while the input can move it by at most 0.2 a step:
  // the feedback saturates.
  EXPECT_GT(r.projected_inputs.successes, 0);
  for (const auto& path : r.sample_paths)
    for (size_t k = 1; k < path.size(); ++k)
      EXPECT_LE(std::abs(path[k](0) - path[k - 1](0)), 0.2 + 0.05) << k;
}

// The command line. Needs `simulate` registered in src/cli/commands.cc.
TEST(SimulateCli, WritesTheReportAndThePlot) {
  const std::string dir = testing::TempDir();
  auto r = RunCli("simulate " + SourcePath("specs/quadrotor_inspection_both.yaml") + " " +
                  SourcePath("specs/plans/quadrotor_inspection_both.json") +
                  " --runs 40 --seed 3 --threads 2 --out " + dir + "/report.json --plot " + dir +
                  "/runs.svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("formula on the true states"), std::string::npos) << r.out;
  std::ifstream in(dir + "/report.json");
  nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "idprtl-simulation/1");
  EXPECT_EQ(j["runs"], 40);
  EXPECT_EQ(j["satisfied"]["true_state"]["trials"], 40);
  std::ifstream svg(dir + "/runs.svg");
  std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
}

TEST(SimulateCli, BadInputExitsTwoWithOneLineAndNoFile) {
  const std::string dir = testing::TempDir();
  const std::string spec = SourcePath("specs/quadrotor_inspection_both.yaml");
  const std::string plan = SourcePath("specs/plans/quadrotor_inspection_both.json");
  auto r = RunCli("simulate " + spec + " " + dir + "/missing.json --out " + dir + "/r.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind(dir + "/missing.json: ", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.json"));
  // A plan for another system: 3 inputs against a 1-input spec.
  std::ofstream(dir + "/scalar.yaml") << kScalarSpec;
  r = RunCli("simulate " + dir + "/scalar.yaml " + plan + " --out " + dir + "/r.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, plan + ": plan.inputs[0]: expected 1 inputs (the spec's), got 3\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.json"));
  r = RunCli("simulate " + spec + " " + plan + " --runs 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "simulate: --runs: must be at least 1, got 0\n");
  r = RunCli("simulate " + spec + " " + plan + " --state-weight -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "simulate: --state-weight: must be positive and finite\n");
  // An unwritable report path.
  r = RunCli("simulate " + spec + " " + plan + " --runs 2 --out " + dir + "/no/such/dir/r.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
}  // namespace idprtl
