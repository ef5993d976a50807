// The plan verifier on the shipped reference plan and on variants that must fail, each for
// its own reason.
#include <gtest/gtest.h>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::RunCli;
using testing::SourcePath;
using testing::SpecFromText;
using K = Violation::Kind;

Problem Both() { return LoadSpec(SourcePath("specs/quadrotor_inspection_both.yaml")); }
Plan Reference() {
  return *ReadPlanFile(SourcePath("specs/plans/quadrotor_inspection_both.json")).plan;
}

TEST(Verifier, ShippedQuadrotorPlanIsValidForBothFormulas) {
  Plan plan = Reference();
  VerifyResult r = VerifyPlan(Both(), plan);
  EXPECT_TRUE(r.valid) << r.message;
  EXPECT_GT(r.laps, 1);  // the hover loop's covariance is unrolled until it converges
  Problem paper = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  VerifyResult r2 = VerifyPlan(paper, plan);
  EXPECT_TRUE(r2.valid) << r2.message;
}

TEST(Verifier, InputOutOfBoundsIsReportedWithStepAndInput) {
  Plan plan = Reference();
  plan.inputs[5](1) = 1.25;
  plan.beliefs.clear();
  VerifyResult r = VerifyPlan(Both(), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kInputBounds);
  EXPECT_EQ(r.violation.position, 5);
  EXPECT_EQ(r.message, "step 5: input 'ay' = 1.25 is outside [-1, 1] by 0.25");
}

TEST(Verifier, MeanLeavingStateBoundsIsReported) {
  Plan plan = *ReadPlanFile(SourcePath("tests/data/plans/quadrotor_inspection_both.too_high.json")).plan;
  VerifyResult r = VerifyPlan(Both(), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kStateBounds);
  EXPECT_NE(r.message.find("mean of 'pz'"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("leaves state_bounds [0, 6]"), std::string::npos) << r.message;
}

TEST(Verifier, LoopThatDoesNotCloseIsReported) {
  Plan plan = Reference();
  plan.loop_start = 100;  // the mean at step 100 is over the line, far from home
  VerifyResult r = VerifyPlan(Both(), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kLoopNotClosed);
  EXPECT_NE(r.message.find("the loop does not close"), std::string::npos) << r.message;
}

TEST(Verifier, SkippedPoleFailsTheBothFormula) {
  Plan plan = *ReadPlanFile(SourcePath("tests/data/plans/quadrotor_inspection_both.skip_pole1.json")).plan;
  VerifyResult r = VerifyPlan(Both(), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kFormula);
  const std::string head =
      "formula fails: 'pole1 & F pole2' never holds from step 0 on, through the loop forever; "
      "'pole1' never holds; closest: at step ";
  EXPECT_EQ(r.message.substr(0, head.size()), head) << r.message;
  EXPECT_EQ(r.violation.atom.rfind("pole1.", 0), 0u) << r.message;
}

TEST(Verifier, StatedBeliefsMustMatchTheInputs) {
  Plan plan = Reference();
  plan.beliefs[40].mean(0) += 1e-3;
  VerifyResult r = VerifyPlan(Both(), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kBeliefMismatch);
  EXPECT_EQ(r.violation.position, 40);
}

const char* kLine = R"YAML(
name: line
system:
  states: [x]
  A: [[1.0]]
  B: [[1.0]]
  C: [[1.0]]
  disturbance: [[0.1]]
  noise: {diagonal: ["min(1, 0.001 + (x - 5)^2)"]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10], upper: [10]}
initial: {mean: [0.0], covariance: [[0.01]]}
predicates:
  a: {box: {x: [-1, 3]}}
  b: {box: {x: [2.5, 3.5]}}
  near: {box: {x: [-0.6, 0.6]}}
  c: {box: {x: [4.7, 5.3]}}
)YAML";

Problem LineSpec(const std::string& formula) {
  return SpecFromText(std::string(kLine) + "formula: \"" + formula + "\"\n");
}

TEST(Verifier, UntilUnfulfilledAtTheEndOfAPlanWithoutLoop) {
  Problem pb = LineSpec("a U b");
  Plan plan;
  plan.inputs = {Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, 1.0)};
  VerifyResult r = VerifyPlan(pb, plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kFormula);
  EXPECT_EQ(r.message,
            "formula fails: 'a U b' is unfulfilled by the end of the plan (from step 0 on; a "
            "plan without loop must fulfil U / F within its steps)");
}

TEST(Verifier, CovarianceGrowthBreaksAnAtomOnALaterLapOnly) {
  // Hover at x = 0, where the sensor is poor (W = 1): the small initial covariance grows
  // lap after lap towards about 0.27, and `near` needs variance below about 0.133.
  Problem pb = LineSpec("F G near");
  Plan plan;
  plan.inputs = {Eigen::VectorXd::Zero(1)};
  plan.loop_start = 0;
  VerifyResult r = VerifyPlan(pb, plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kFormula);
  EXPECT_GE(r.violation.lap, 2) << r.message;
  EXPECT_NE(r.message.find("lap"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("near.x."), std::string::npos) << r.message;
}

TEST(Verifier, LoopWhoseCovarianceShrinksHoldsAndTheFirstLapDecides) {
  // Fly to x = 5 (good sensor) and hover there: `c` needs variance below about 0.033, which
  // the hover reaches; S[H] <= S[l], so later laps are no less certain and the first decides.
  Problem pb = LineSpec("F G c");
  Plan plan;
  for (int k = 0; k < 5; ++k) plan.inputs.push_back(Eigen::VectorXd::Constant(1, 1.0));
  plan.inputs.push_back(Eigen::VectorXd::Zero(1));
  plan.loop_start = 5;
  VerifyResult r = VerifyPlan(pb, plan);
  EXPECT_TRUE(r.valid) << r.message;
  EXPECT_EQ(r.laps, 1);
  EXPECT_EQ(r.lap_rule, LapUnrolling::Rule::kFirstLap);
  // Without the rule the laps are unrolled until the lap-start covariance converges.
  VerifyOptions exact;
  exact.convergence_tolerance = 1e-13;
  // Moving the hover point out of the box breaks it, at the loop.
  plan.inputs[4](0) = 0.5;  // hover at x = 4.5
  VerifyResult bad = VerifyPlan(pb, plan);
  EXPECT_FALSE(bad.valid);
  EXPECT_EQ(bad.violation.kind, K::kFormula);
}

TEST(Verifier, CliExitCodes) {
  const std::string spec = SourcePath("specs/quadrotor_inspection_both.yaml");
  auto ok = RunCli("verify " + spec + " " + SourcePath("specs/plans/quadrotor_inspection_both.json"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.out.rfind("valid: 248 steps, loop from step 247", 0), 0u) << ok.out;
  auto bad = RunCli("verify " + spec + " " + SourcePath("tests/data/plans/quadrotor_inspection_both.skip_pole1.json"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.out.rfind("invalid: formula fails", 0), 0u) << bad.out;
  auto missing = RunCli("verify " + spec + " /nonexistent/plan.json");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "/nonexistent/plan.json: cannot open file\n");
}

}  // namespace
}  // namespace idprtl
