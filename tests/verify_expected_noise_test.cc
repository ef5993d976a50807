// `execution.noise: expected` (an idprtl extension of spec 1.1, docs/closed_loop.md, "Expected
// noise"): the closed-loop chances are certified on S~ + D~, the covariances of the recursion
// with W taken as its expectation along the true state. The spec key, the recursion, the
// verifier (laps on it), plan files, and a solved plan flown by `simulate`.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "control/noise_margin.h"
#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/simulate.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SpecErrorOf;
using testing::SpecFromText;
using testing::TempDir;

// A 1-D hover at x = 0 under a sensor best there: W(x) = 0.01 + 4 x^2 (quadratic: its
// expectation over N(0, T) is 0.01 + 4 T, and the 3-point quadrature is exact), R = 0.01.
std::string Hover(double home, const std::string& noise,
                  const std::string& w = "{diagonal: [\"0.01 + 4 * x0^2\"]}", double S0 = 1e-4,
                  double input_bound = 1.0) {
  std::ostringstream os;
  os.precision(17);
  os << R"(name: expected-hover
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0.01]]
  noise: )" << w << R"(
  input_bounds: {lower: [)" << -input_bound << "], upper: [" << input_bound << R"(]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0], covariance: [[)" << S0 << R"(]]}
predicates: {home: {box: {x0: [)" << -home << ", " << home << R"(]}}}
formula: "G home"
execution: {chance: closed_loop)" << noise << "}\n";
  return os.str();
}

Plan HoverPlan(int steps = 1) {
  Plan plan;
  for (int k = 0; k < steps; ++k) plan.inputs.push_back(Eigen::VectorXd::Zero(1));
  plan.loop_start = steps - 1;
  return plan;
}

// The steady sd of the hover's true state, by hand: nominal (W at the mean, 0.01) and expected
// (W~ = 0.01 + 4 T, T the pre-measurement spread). F = -0.618... for Q = R_u = 1.
void SteadySd(double* nominal, double* expected) {
  const double P = (1.0 + std::sqrt(5.0)) / 2.0, M = 1.0 - P / (1.0 + P);
  double S = 1e-4, D = 0.0, Se = 1e-4, De = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double G = S + 0.01, Sn = G - G * G / (G + 0.01);
    D = M * M * D + G - Sn;
    S = Sn;
    const double Ge = Se + 0.01, T = M * M * De + Ge, W = 0.01 + 4.0 * T;
    const double Sen = Ge - Ge * Ge / (Ge + W);
    De = T - Sen;
    Se = Sen;
  }
  *nominal = std::sqrt(S + D);
  *expected = std::sqrt(Se + De);
}

TEST(ExpectedNoise, TheSpecKeyDefaultsToNominal) {
  EXPECT_EQ(SpecFromText(Hover(1, "")).execution.noise, ExecutionSettings::Noise::kNominal);
  EXPECT_FALSE(ChanceModel(SpecFromText(Hover(1, ""))).expected_noise());
  const Problem pb = SpecFromText(Hover(1, ", noise: expected"));
  EXPECT_TRUE(pb.execution.expected_noise());
  EXPECT_TRUE(ChanceModel(pb).expected_noise());
  // With constant noise the two recursions are one: nothing changes.
  const Problem flat = SpecFromText(Hover(1, ", noise: expected", "[[0.01]]"));
  EXPECT_TRUE(flat.execution.expected_noise());
  EXPECT_FALSE(ChanceModel(flat).expected_noise());
  EXPECT_TRUE(ComputeExpectedNoiseCovariances(flat, SimulatePlan(flat, HoverPlan(3).inputs)).S.empty());
}

TEST(ExpectedNoise, CovariancesFollowTheRecursionByHand) {
  const Problem pb = SpecFromText(Hover(1, ", noise: expected"));
  const std::vector<Belief> beliefs = SimulatePlan(pb, HoverPlan(40).inputs);
  const ExpectedNoiseCovariances e = ComputeExpectedNoiseCovariances(pb, beliefs);
  ASSERT_EQ(e.S.size(), 41u);
  ASSERT_EQ(e.D.size(), 41u);
  const double P = (1.0 + std::sqrt(5.0)) / 2.0, M = 1.0 - P / (1.0 + P);
  double S = 1e-4, D = 0.0;
  for (int k = 0; k <= 40; ++k) {
    EXPECT_NEAR(e.S[k](0, 0), S, 1e-12 * std::max(1.0, S)) << k;
    EXPECT_NEAR(e.D[k](0, 0), D, 1e-12) << k;
    const double G = S + 0.01, T = M * M * D + G, W = 0.01 + 4.0 * T;
    const double Sn = G - G * G / (G + W);
    D = T - Sn;
    S = Sn;
  }
  // Larger than the contract's S + D: the sensor is worse off the mean.
  const ChanceModel chance(pb);
  const std::vector<Eigen::MatrixXd> Dn = chance.EstimateCovariances(beliefs);
  EXPECT_GT(e.S[40](0, 0) + e.D[40](0, 0), 1.2 * (beliefs[40].covariance(0, 0) + Dn[40](0, 0)));
}

// A home box that the contract's S + D fits and S~ + D~ does not: valid under nominal, invalid
// under expected, where the exact laps on the expected recursion find the failure; a box wide
// enough for S~ + D~ is valid, the laps running until S~ and D~ converge.
TEST(ExpectedNoise, TheVerifierJudgesTheLoopOnTheExpectedNoise) {
  double sd_nominal = 0.0, sd_expected = 0.0;
  SteadySd(&sd_nominal, &sd_expected);
  ASSERT_GT(sd_expected, 1.3 * sd_nominal);
  const double q = ChanceQuantile(0.05);
  const double between = q * 0.5 * (sd_nominal + sd_expected), wide = q * sd_expected * 1.02;
  {
    VerifyResult r = VerifyPlan(SpecFromText(Hover(between, "")), HoverPlan());
    EXPECT_TRUE(r.valid) << r.message;
    EXPECT_NE(r.message.find("closed-loop chances (S + D)"), std::string::npos) << r.message;
  }
  {
    VerifyResult r = VerifyPlan(SpecFromText(Hover(between, ", noise: expected")), HoverPlan());
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.violation.kind, Violation::Kind::kFormula) << r.message;
    EXPECT_NE(r.message.find("'home"), std::string::npos) << r.message;
  }
  {
    VerifyResult r = VerifyPlan(SpecFromText(Hover(wide, ", noise: expected")), HoverPlan());
    EXPECT_TRUE(r.valid) << r.message;
    EXPECT_EQ(r.lap_rule, LapUnrolling::Rule::kConverged);
    EXPECT_GT(r.laps, 10);
    EXPECT_NE(r.message.find("on the expected noise (S~ + D~)"), std::string::npos) << r.message;
  }
}


// The back-offs are on D~ too. From S0 = 0.5 the contract's D peaks at 0.50 (back-off
// q |F| sqrt(D) = 0.72), while D~ peaks at 0.10 (0.32): with W~ above W(m) the filter corrects
// less, so its mean wanders less. Inputs bounded by 0.5: the contract's plan fails its
// back-off, the expected-noise one keeps it.
TEST(ExpectedNoise, TheInputBackoffIsOnDTilde) {
  const std::string quadratic = "{diagonal: [\"0.01 + 4 * x0^2\"]}";
  {
    VerifyResult r = VerifyPlan(SpecFromText(Hover(5, "", quadratic, 0.5, 0.5)), HoverPlan(30));
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.violation.kind, Violation::Kind::kInputBounds) << r.message;
  }
  {
    const Problem pb = SpecFromText(Hover(5, ", noise: expected", quadratic, 0.5, 0.5));
    VerifyResult r = VerifyPlan(pb, HoverPlan(30));
    EXPECT_TRUE(r.valid) << r.message;
    const ExpectedNoiseCovariances e = ComputeExpectedNoiseCovariances(pb, SimulatePlan(pb, HoverPlan(30).inputs));
    double peak = 0.0;
    for (const Eigen::MatrixXd& D : e.D) peak = std::max(peak, D(0, 0));
    EXPECT_NEAR(peak, 0.1016, 1e-3);
  }
}

TEST(ExpectedNoise, PlanFilesCarryAndCheckTheExpectedCovariances) {
  const Problem pb = SpecFromText(Hover(1, ", noise: expected"));
  PlanFile f;
  f.spec = pb.name;
  f.status = PlanStatus::kFeasible;
  Plan plan = HoverPlan(6);
  AttachEstimates(pb, &plan);
  ASSERT_EQ(plan.expected_covariances.size(), 7u);
  ASSERT_EQ(plan.expected_estimates.size(), 7u);
  f.plan = plan;
  const std::string text = PlanFileToJson(f);
  PlanFile back = ParsePlanFile(text, "p.json");
  ASSERT_TRUE(back.plan);
  for (int k = 0; k <= 6; ++k) {
    EXPECT_EQ(back.plan->expected_covariances[k], plan.expected_covariances[k]);
    EXPECT_EQ(back.plan->expected_estimates[k], plan.expected_estimates[k]);
  }
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, *back.plan, "p.json"); }), "");
  Plan missing = plan;
  missing.expected_estimates.clear();
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, missing, "p.json"); }),
            "p.json: plan.expected_estimate_covariances: missing (the spec's execution.noise is "
            "expected: the plan must carry S~ and D~)");
  Plan wrong = plan;
  wrong.expected_covariances[2](0, 0) *= 1.001;
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, wrong, "p.json"); })
                .rfind("p.json: plan.expected_covariances[2]: differs from the S~ recomputed", 0),
            0u);
  Plan shape = plan;
  shape.expected_estimates[1] = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(pb, shape, "p.json"); }),
            "p.json: plan.expected_estimate_covariances[1]: expected a finite 1 x 1 matrix");
  // Under the nominal noise they are informative only.
  EXPECT_EQ(SpecErrorOf([&] { CheckPlanFitsProblem(SpecFromText(Hover(1, "")), missing, "p.json"); }), "");
  // A malformed list is bad input when read.
  std::string bad = text;
  const size_t at = bad.find("\"expected_covariances\": [");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 25, "\"expected_covariances\": [null, ");
  EXPECT_EQ(SpecErrorOf([&] { ParsePlanFile(bad, "p.json"); })
                .rfind("p.json: plan.expected_covariances", 0),
            0u)
      << SpecErrorOf([&] { ParsePlanFile(bad, "p.json"); });

  // At the command line: exit 2, one line naming the file and the key, for verify.
  const std::string dir = TempDir();
  {
    std::ofstream(dir + "/spec.yaml") << Hover(1, ", noise: expected");
    PlanFile g = f;
    g.plan = missing;
    std::ofstream(dir + "/plan.json") << PlanFileToJson(g);
  }
  const auto r = RunCli("verify " + dir + "/spec.yaml " + dir + "/plan.json");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err, dir + "/plan.json: plan.expected_estimate_covariances: missing (the spec's "
                         "execution.noise is expected: the plan must carry S~ and D~)\n");
}

// End to end on a 2-D camera task: the solver's plans under noise: expected are valid on the
// expected noise and, flown by `simulate` (the filter with W at its own estimate, the noise
// drawn at the true state), every certified (atom, position) pair holds: at most 1% below
// 1 - eps - 3 SE and none below 0.9. Under the nominal noise the worst pair is lower.
TEST(ExpectedNoise, SolvedPlansHoldEveryCertifiedPairWhenFlown) {
  std::ifstream in(testing::SourcePath("tests/data/specs/closed_loop_2d_camera.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string nominal_text = ss.str();
  std::string expected_text = nominal_text;
  const std::string key = "chance: closed_loop}";
  ASSERT_NE(expected_text.find(key), std::string::npos);
  expected_text.replace(expected_text.find(key), key.size(), "chance: closed_loop, noise: expected}");
  double worst_nominal = 1.0, worst_expected = 1.0;
  for (int seed : {0, 1}) {
    for (bool expected : {false, true}) {
      const Problem pb = SpecFromText(expected ? expected_text : nominal_text);
      ASSERT_EQ(ChanceModel(pb).expected_noise(), expected);
      Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
      so.seed = seed;
      Synthesizer synthesizer(pb, so);
      const Synthesizer::Result r = synthesizer.Solve();
      ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
      const VerifyResult v = VerifyPlan(pb, *r.plan);
      EXPECT_TRUE(v.valid) << v.message;
      if (expected) {
        EXPECT_EQ(r.plan->expected_covariances.size(), r.plan->inputs.size() + 1);
        EXPECT_NE(v.message.find("expected noise"), std::string::npos) << v.message;
      }
      SimulateOptions opt;
      opt.runs = 4000;
      opt.seed = 1;
      opt.threads = 2;
      opt.sample_paths = 0;
      const SimulationResult s = Simulate(pb, *r.plan, opt);
      ASSERT_GT(s.certified_pairs, 1000);
      (expected ? worst_expected : worst_nominal) =
          std::min(expected ? worst_expected : worst_nominal, s.certified_worst_fraction);
      if (expected) {
        EXPECT_LE(s.certified_below_3se, s.certified_pairs / 100) << "seed " << seed;
        EXPECT_EQ(s.certified_below_090, 0) << "seed " << seed << ", worst " << s.certified_worst_fraction;
      }
    }
  }
  EXPECT_GT(worst_expected, worst_nominal);
}

}  // namespace
}  // namespace idprtl
