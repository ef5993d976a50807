// The search-side noise margin (src/control/noise_margin.h): its recursion is the contract's
// S + D when the noise is taken at the nominal mean, its expected noise is exact for a quartic
// field, and it is inactive where it must change nothing.
#include "control/noise_margin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "idprtl/abstract_path.h"
#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/plan.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

const char* kQuartic = R"(
name: quartic
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0002, 0.0002, 0.0006, 0.0006]}
  noise: {diagonal: ["0.001 + 4 * ((px - 1)^2 + (py - 2)^2)^2", "0.002 + (px - 1)^2"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-5, -5, -5, -5], upper: [5, 5, 5, 5]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {px: [0.5, 1.5], py: [1.5, 2.5]}}
formula: "F goal"
execution: {state_weight: 5, chance: closed_loop}
)";

std::vector<Belief> SomeRun(const Problem& pb, int steps) {
  std::vector<Eigen::VectorXd> inputs;
  for (int k = 0; k < steps; ++k) inputs.push_back(Eigen::Vector2d(0.3 * std::cos(0.2 * k), 0.4));
  return SimulatePlan(BeliefDynamics(pb), pb.initial, inputs);
}

TEST(NoiseMargin, IsTheContractsCovarianceWithConstantNoise) {
  std::string text = kQuartic;
  const std::string field = "[\"0.001 + 4 * ((px - 1)^2 + (py - 2)^2)^2\", \"0.002 + (px - 1)^2\"]";
  text.replace(text.find(field), field.size(), "[0.01, 0.03]");
  const Problem pb = ParseSpec(text, "quartic.yaml");
  const ChanceModel chance(pb);
  EXPECT_FALSE(internal::NoiseMargin(pb, chance, true).active());  // constant noise: no margin
  const internal::NoiseMargin margin(pb, chance, true, /*force=*/true);
  ASSERT_TRUE(margin.active());
  const std::vector<Belief> beliefs = SomeRun(pb, 40);
  const std::vector<Eigen::MatrixXd> D = chance.EstimateCovariances(beliefs);
  const std::vector<Eigen::MatrixXd> sigma = margin.Along(beliefs);
  for (size_t k = 0; k < beliefs.size(); ++k) {
    const Eigen::MatrixXd SD = beliefs[k].covariance + D[k];
    EXPECT_LE((margin.State(sigma[k]) - SD).cwiseAbs().maxCoeff(), 1e-12 * (1 + SD.norm())) << k;
    EXPECT_LE((margin.Estimate(sigma[k]) - D[k]).cwiseAbs().maxCoeff(), 1e-12 * (1 + SD.norm())) << k;
  }
}

TEST(NoiseMargin, ExpectedNoiseIsExactForAQuarticField) {
  const Problem pb = ParseSpec(kQuartic, "quartic.yaml");
  const internal::NoiseMargin margin(pb, ChanceModel(pb), true);
  ASSERT_TRUE(margin.active());
  Eigen::VectorXd m(4);
  m << 1.05, 1.9, 0.3, -0.2;
  Eigen::MatrixXd P(4, 4);
  P << 0.02, 0.006, 0.001, 0, 0.006, 0.03, 0, 0.002, 0.001, 0, 0.01, 0, 0, 0.002, 0, 0.01;
  Eigen::MatrixXd W;
  margin.ExpectedNoise(m, P, &W);
  // Monte Carlo reference (fixed seed): E[W] over N(m, P).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> z;
  const Eigen::MatrixXd L = P.llt().matrixL();
  const int runs = 400000;
  double w0 = 0, w1 = 0, w0sq = 0;
  for (int r = 0; r < runs; ++r) {
    Eigen::VectorXd e(4);
    for (int i = 0; i < 4; ++i) e(i) = z(rng);
    const Eigen::VectorXd x = m + L * e;
    const double r2 = (x(0) - 1) * (x(0) - 1) + (x(1) - 2) * (x(1) - 2);
    const double a = 0.001 + 4 * r2 * r2;
    w0 += a;
    w0sq += a * a;
    w1 += 0.002 + (x(0) - 1) * (x(0) - 1);
  }
  w0 /= runs;
  w1 /= runs;
  const double se0 = std::sqrt((w0sq / runs - w0 * w0) / runs);
  EXPECT_NEAR(W(0, 0), w0, 5 * se0);
  EXPECT_NEAR(W(1, 1), w1, 1e-3 * w1 + 5e-5);
  EXPECT_DOUBLE_EQ(W(0, 1), 0.0);
  // Far above the noise at the mean (0.001 + 4 * 0.0125^2 = 0.0016): the margin has effect.
  EXPECT_GT(W(0, 0), 3 * (0.001 + 4 * std::pow(0.05 * 0.05 + 0.1 * 0.1, 2)));
  // Never below the noise at the mean.
  Eigen::MatrixXd W_mean = pb.system.noise.Evaluate(m);
  EXPECT_GE(W(0, 0), W_mean(0, 0));
  EXPECT_GE(W(1, 1), W_mean(1, 1));
}

TEST(NoiseMargin, InactiveUnderMloOrWhenDisabled) {
  std::string text = kQuartic;
  const Problem closed = ParseSpec(text, "quartic.yaml");
  EXPECT_FALSE(internal::NoiseMargin(closed, ChanceModel(closed), false).active());
  text.replace(text.find("chance: closed_loop"), 19, "chance: mlo");
  const Problem mlo = ParseSpec(text, "quartic.yaml");
  EXPECT_FALSE(internal::NoiseMargin(mlo, ChanceModel(mlo), true).active());
}

// End to end: a 2-D closed-loop task under a steep camera field. The plan of the search
// without the margin has certified pairs that fail in execution (the true state sees a larger
// W than the nominal mean); with the margin at the spec's own chance level every certified
// pair holds at 1 - eps within 3 standard errors. Both plans are valid on the contract.
TEST(NoiseMargin, TheMarginsPlanHoldsItsCertifiedPairsWhenFlown) {
  const Problem pb = LoadSpec(testing::SourcePath("tests/data/specs/closed_loop_2d_camera.yaml"));
  auto fly = [&](bool margin) {
    Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
    so.seed = 0;
    so.noise_margin = margin;
    so.noise_margin_eps_factor = 1.0;
    so.noise_margin_fallback = false;  // the margin's own plan, not the margin-free search's
    so.statistical_check = false;       // the search's plans as they come (the check would replace them)
    Synthesizer synthesizer(pb, so);
    Synthesizer::Result r = synthesizer.Solve();
    EXPECT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
    if (!r.plan) return SimulationResult{};
    EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
    SimulateOptions opt;
    opt.runs = 4000;
    opt.seed = 1;
    opt.threads = 2;
    opt.sample_paths = 0;
    // The pairs of the plan's own certificate: its cells (as `idprtl simulate` does).
    std::vector<std::vector<std::string>> cells;
    for (const auto& cell : r.path->required) cells.push_back(CellNames(pb, cell));
    return Simulate(pb, *r.plan, opt, cells);
  };
  const SimulationResult without = fly(false);
  const SimulationResult with = fly(true);
  ASSERT_GT(without.required.size(), 100u);
  ASSERT_GT(with.required.size(), 100u);
  EXPECT_GE(without.pairs_below_3se, 1) << "worst " << without.worst_pair_fraction;
  EXPECT_EQ(with.pairs_below_3se, 0) << "worst " << with.worst_pair_fraction;
  EXPECT_GT(with.worst_pair_fraction, without.worst_pair_fraction);
}

// A visit that S + D certifies but the margin does not is no visit yet: the run stays in its
// cell there and the plan's cell changes where the margin certifies the next cell as well.
// Before, such a belief ended the walk, so a plan never passed through one (the first
// expectation below failed); every cell entry of the plan holds on the margin.
TEST(NoiseMargin, AVisitWaitsUntilTheMarginCertifiesIt) {
  const Problem pb = LoadSpec(testing::SourcePath("tests/data/specs/closed_loop_2d_camera.yaml"));
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.seed = 0;
  so.noise_margin_fallback = false;
  Synthesizer synthesizer(pb, so);
  const Synthesizer::Result r = synthesizer.Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  const Plan& plan = *r.plan;
  ASSERT_TRUE(VerifyPlan(pb, plan).valid);
  ASSERT_EQ(static_cast<int>(plan.cells.size()), plan.steps() + 1);
  const ChanceModel chance(pb);
  const std::vector<Belief> beliefs = SimulatePlan(BeliefDynamics(pb), pb.initial, plan.inputs);
  const std::vector<Eigen::MatrixXd> D = chance.EstimateCovariances(beliefs);
  const internal::NoiseMargin margin(pb, chance, true);
  ASSERT_TRUE(margin.active());
  const std::vector<Eigen::MatrixXd> sigma = margin.Along(beliefs);
  Problem at_margin = pb;  // the margin's atoms: chance 1 - 2 eps (the default factor)
  for (Atom& atom : at_margin.atoms) atom.q = ChanceQuantile(std::min(0.5, 2.0 * atom.eps));
  auto holds = [&](const Problem& p, int cell, const Eigen::VectorXd& mean, const Eigen::MatrixXd& P) {
    for (int node : r.path->required[cell])
      if (!HoldsAtBelief(p, node, Belief{mean, P})) return false;
    return true;
  };
  int waited = 0, entries = 0;
  for (int k = 1; k <= plan.steps(); ++k) {
    const int cell = plan.cells[k];
    const Eigen::VectorXd& m = beliefs[k].mean;
    const Eigen::MatrixXd contract = chance.Covariance(beliefs[k].covariance, D[k]);
    if (cell != plan.cells[k - 1]) {
      ++entries;
      EXPECT_TRUE(holds(at_margin, cell, m, margin.State(sigma[k]))) << "entry of cell " << cell << " at " << k;
    } else if (cell + 1 < static_cast<int>(r.path->required.size()) && holds(pb, cell + 1, m, contract) &&
               !holds(at_margin, cell + 1, m, margin.State(sigma[k]))) {
      ++waited;  // S + D certifies the next cell here, the margin not yet
    }
  }
  EXPECT_GE(entries, 1);
  EXPECT_GE(waited, 1);
}

// The fallback to the search without the margin waits: the searches of a path run with the
// margin alone for their first margin_only_attempts (Synthesizer::Options). A margin at chance
// 1 - 1e-12 eps cannot be met, so with 2 margin-only attempts the first two searches fail and
// the plan comes from a later one's fallback; with 0, the first search may fall back.
TEST(NoiseMargin, TheFallbackWaitsForTheMarginOnlyAttempts) {
  const Problem pb = LoadSpec(testing::SourcePath("tests/data/specs/closed_loop_2d_camera.yaml"));
  auto solve = [&](int margin_only, std::vector<Synthesizer::Iteration>* its) {
    Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
    so.seed = 0;
    so.samples = 300;
    so.noise_margin_eps_factor = 1e-12;
    so.margin_only_attempts = margin_only;
    so.statistical_check = false;  // the search's iterations only (the check adds rounds of its own)
    Synthesizer synthesizer(pb, so);
    synthesizer.set_progress([&](const Synthesizer::Iteration& it) { its->push_back(it); });
    return synthesizer.Solve();
  };
  std::vector<Synthesizer::Iteration> waited, at_once;
  const Synthesizer::Result w = solve(2, &waited);
  const Synthesizer::Result a = solve(0, &at_once);
  ASSERT_EQ(w.status, Synthesizer::Status::kFeasible) << w.message;
  ASSERT_EQ(a.status, Synthesizer::Status::kFeasible) << a.message;
  ASSERT_GE(waited.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_FALSE(waited[i].success) << waited[i].outcome;
    EXPECT_EQ(waited[i].outcome.find("without the noise margin"), std::string::npos) << waited[i].outcome;
  }
  EXPECT_TRUE(waited.back().success);
  EXPECT_NE(waited.back().outcome.find("without the noise margin"), std::string::npos) << waited.back().outcome;
  EXPECT_LT(at_once.size(), waited.size());
  EXPECT_NE(at_once.back().outcome.find("without the noise margin"), std::string::npos) << at_once.back().outcome;
}

}  // namespace
}  // namespace idprtl
