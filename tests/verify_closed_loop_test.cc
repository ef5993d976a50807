// The verifier under `execution.chance: closed_loop` (atoms on S + D, the executed input's
// back-off, laps until S and D converge) and the contract's lap rule in both modes.
#include <gtest/gtest.h>

#include <fstream>

#include "idprtl/control.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SpecFromText;
using testing::TempDir;
using K = Violation::Kind;

// An undisturbed 1-D hover: A = B = C = 1, R = 0, W = 1. S[k] = 1 / (1 + k) shrinks like 1/k,
// so the lap-start covariance never converges to 1e-13 within any practical number of laps.
std::string Hover(const std::string& execution, double home = 3.0) {
  return R"(name: hover
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0]]
  noise: [[1]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0], covariance: [[1]]}
predicates: {home: {box: {x0: [-)" +
         std::to_string(home) + ", " + std::to_string(home) + R"(]}}}
formula: "G home"
)" + execution;
}

Plan HoverPlan() {
  Plan plan;
  plan.inputs = {Eigen::VectorXd::Zero(1)};
  plan.loop_start = 0;
  return plan;
}

TEST(LapRule, SlowlyConvergingHoverIsValidUnderMlo) {
  Problem pb = SpecFromText(Hover(""));
  VerifyResult r = VerifyPlan(pb, HoverPlan());
  EXPECT_TRUE(r.valid) << r.message;
  EXPECT_EQ(r.lap_rule, LapUnrolling::Rule::kFirstLap);
  EXPECT_EQ(r.message, "valid: 1 steps, loop from step 0 (the first lap decides: S[H] <= S[l])");
  // Without the rule the exact laps do not converge: what the verifier said before.
  Eigen::MatrixXd S = pb.initial.covariance;
  for (int lap = 0; lap < 10000; ++lap) S(0, 0) = S(0, 0) / (S(0, 0) + 1.0);
  EXPECT_GT(S(0, 0), 1e-5);  // still 1/10001, changing by 1e-4 relative per lap
}

Plan LongHoverPlan() {  // hover 20 steps, then loop on the last one
  Plan plan;
  plan.inputs.assign(20, Eigen::VectorXd::Zero(1));
  plan.loop_start = 19;
  return plan;
}

TEST(LapRule, SlowlyConvergingHoverIsValidUnderClosedLoop) {
  // D shrinks like 1/k^2 and does not converge either; S[H] <= S[l], and D of the later laps
  // is bounded by the recursion driven by min(1, |C'W^-1 C| |G|) G of the first lap.
  Problem pb = SpecFromText(Hover("execution: {chance: closed_loop}\n"));
  VerifyResult r = VerifyPlan(pb, LongHoverPlan());
  EXPECT_TRUE(r.valid) << r.message;
  EXPECT_EQ(r.lap_rule, LapUnrolling::Rule::kBoundedLaps);
  EXPECT_NE(r.message.find("closed-loop chances (S + D)"), std::string::npos) << r.message;
}

TEST(LapRule, TheRuleOnlyProvesValidity) {
  // A box that the first lap misses (sd 1 at step 0): the rule proves validity only, so a
  // failure is left to the exact laps, which here do not converge; the verifier says so.
  Problem pb = SpecFromText(Hover("", 1.0));
  VerifyResult r = VerifyPlan(pb, HoverPlan());
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kNotConverged);
}

TEST(LapRule, HoverIsValidThroughTheCli) {
  const std::string dir = TempDir();
  const std::string spec = dir + "/hover.yaml", cl = dir + "/hover_cl.yaml", plan = dir + "/p.json";
  std::ofstream(spec) << Hover("");
  std::ofstream(cl) << Hover("execution: {chance: closed_loop}\n");
  PlanFile pf;
  pf.spec = "hover";
  pf.status = PlanStatus::kFeasible;
  pf.plan = HoverPlan();
  WritePlanFile(pf, plan);
  auto r = RunCli("verify " + spec + " " + plan);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "valid: 1 steps, loop from step 0 (the first lap decides: S[H] <= S[l])\n");
  // Under closed_loop the plan must carry F and D: without them it is bad input.
  auto missing = RunCli("verify " + cl + " " + plan);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, plan + ": plan.feedback_gain: missing (the spec's execution.chance is "
                                "closed_loop: the plan must carry F)\n");
  Problem pb = SpecFromText(Hover("execution: {chance: closed_loop}\n"));
  pf.plan = LongHoverPlan();
  AttachEstimates(pb, &*pf.plan);
  WritePlanFile(pf, plan);
  auto ok = RunCli("verify " + cl + " " + plan);
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
}

// 1-D: A = B = C = 1, R = 0.01, W = 1, certain start. Hovering at 0, S grows to about 0.0951
// and D to about 0.0117 (F = -0.618, A + B F = 0.382).
std::string Growing(const std::string& box, const std::string& bound, const std::string& chance) {
  return R"(name: growing
system:
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0.01]]
  noise: [[1]]
  input_bounds: {lower: [-)" + bound + "], upper: [" + bound + R"(]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0], covariance: [[0]]}
predicates: {home: {box: {x0: [-)" + box + ", " + box + R"(]}}}
formula: "G home"
execution: {chance: )" + chance + "}\n";
}

TEST(ClosedLoopVerifier, AtomsAreEvaluatedOnSPlusD) {
  // sd of S alone tends to 0.308 (1.645 sd = 0.507), of S + D to 0.327 (0.538): a box of
  // half-width 0.52 holds under mlo and fails under closed_loop, on a later lap.
  Problem mlo = SpecFromText(Growing("0.52", "1", "mlo"));
  Problem cl = SpecFromText(Growing("0.52", "1", "closed_loop"));
  Plan plan = HoverPlan();
  VerifyResult a = VerifyPlan(mlo, plan);
  EXPECT_TRUE(a.valid) << a.message;
  VerifyResult b = VerifyPlan(cl, plan);
  ASSERT_FALSE(b.valid);
  EXPECT_EQ(b.violation.kind, K::kFormula);
  EXPECT_GE(b.violation.lap, 2) << b.message;
  EXPECT_NE(b.message.find("atom 'home.x0."), std::string::npos) << b.message;
  // A wider box holds: the limit lap repeats once S and D have converged.
  VerifyResult c = VerifyPlan(SpecFromText(Growing("0.6", "1", "closed_loop")), plan);
  EXPECT_TRUE(c.valid) << c.message;
  EXPECT_EQ(c.lap_rule, LapUnrolling::Rule::kConverged);
  EXPECT_GT(c.laps, 10);
}

TEST(ClosedLoopVerifier, InputBackoffFailsOnlyOnALaterLap) {
  // |u| <= 0.05: the nominal input 0 keeps it, and so does the executed one on the first lap
  // (D[0] = 0); as D grows lap after lap, the back-off 1.645 * 0.618 * sqrt(D) passes 0.05.
  Problem cl = SpecFromText(Growing("2", "0.05", "closed_loop"));
  VerifyResult r = VerifyPlan(cl, HoverPlan());
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kInputBounds);
  EXPECT_GE(r.violation.lap, 3) << r.message;
  EXPECT_EQ(r.message.rfind("step 0 (lap ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("with its closed-loop back-off is outside [-0.05, 0.05]"),
            std::string::npos)
      << r.message;
  // The same plan under mlo: no back-off.
  EXPECT_TRUE(VerifyPlan(SpecFromText(Growing("2", "0.05", "mlo")), HoverPlan()).valid);
  // A bound the limit back-off (about 0.110) fits.
  EXPECT_TRUE(VerifyPlan(SpecFromText(Growing("2", "0.2", "closed_loop")), HoverPlan()).valid);
}

TEST(ClosedLoopVerifier, InputBackoffOnThePlansOwnSteps) {
  // Out and back at |u| = 0.18 with |u| <= 0.2: as D grows along the plan's own steps, the
  // back-off passes 0.02 within the first lap.
  Problem cl = SpecFromText(Growing("9", "0.2", "closed_loop"));
  Plan plan;
  for (int k = 0; k < 40; ++k) plan.inputs.push_back(Eigen::VectorXd::Constant(1, k < 20 ? 0.18 : -0.18));
  plan.loop_start = 0;
  VerifyResult r = VerifyPlan(cl, plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kInputBounds);
  EXPECT_EQ(r.violation.lap, 0);
  EXPECT_GE(r.violation.position, 1);
  EXPECT_TRUE(VerifyPlan(SpecFromText(Growing("9", "0.2", "mlo")), plan).valid);
}

}  // namespace
}  // namespace idprtl
