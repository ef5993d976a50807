// The verifier on time-bounded formulas (spec v1.2): windows over the laps the verifier
// unrolls (a window in a late lap sees that lap's covariance), windows past the end of a plan
// without loop, and the messages that name them.

#include <gtest/gtest.h>

#include <string>

#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SpecFromText;
using K = Violation::Kind;

// The line of verify_test.cc: at x = 0 the sensor is poor (W = 1), so a hover there has a
// covariance that grows lap after lap towards its limit.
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
  near: {box: {x: [-0.6, 0.6]}}
)YAML";

Problem LineSpec(const std::string& formula) {
  return SpecFromText(std::string(kLine) + "formula: \"" + formula + "\"\n");
}

Plan Hover() {
  Plan plan;
  plan.inputs = {Eigen::VectorXd::Zero(1)};
  plan.loop_start = 0;  // one step a lap: position k is lap k + 1
  return plan;
}

bool Valid(const std::string& formula, const Plan& plan) { return VerifyPlan(LineSpec(formula), plan).valid; }

TEST(VerifierTimed, WindowsInLateLapsSeeThoseLapsCovariances) {
  // `near` holds on the first laps and fails from lap N + 1 on (position N), as the
  // covariance grows: find N with G[0,b], then every other window must agree with it.
  ASSERT_FALSE(Valid("G near", Hover()));
  int n = -1;
  for (int b = 0; b < 40 && n < 0; ++b)
    if (!Valid("G[0," + std::to_string(b) + "] near", Hover())) n = b;
  ASSERT_GE(n, 2) << "near should hold on the first laps";
  for (int b = 0; b < n + 5; ++b)
    EXPECT_EQ(Valid("F[" + std::to_string(b) + "," + std::to_string(b) + "] near", Hover()), b < n) << b;
  EXPECT_TRUE(Valid("G[" + std::to_string(n - 1) + "," + std::to_string(n - 1) + "] near", Hover()));
  EXPECT_FALSE(Valid("F[" + std::to_string(n) + ",1000000] near", Hover()));  // never again
  EXPECT_TRUE(Valid("F[0,inf] near & G[0," + std::to_string(n - 1) + "] near", Hover()));
  // Nested: from every position of the first n, the next one still has `near`... until n.
  EXPECT_TRUE(Valid("G[0," + std::to_string(n - 2) + "] F[1,1] near", Hover()));
  EXPECT_FALSE(Valid("G[0," + std::to_string(n - 1) + "] F[1,1] near", Hover()));
  // The message names the lap where the window breaks.
  VerifyResult r = VerifyPlan(LineSpec("G[0," + std::to_string(n + 3) + "] near"), Hover());
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.violation.kind, K::kFormula);
  EXPECT_EQ(r.violation.lap, n + 1) << r.message;
  EXPECT_NE(r.message.find("inside its window"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("lap " + std::to_string(n + 1)), std::string::npos) << r.message;
}

TEST(VerifierTimed, WindowsPastTheEndOfAPlanWithoutLoop) {
  Plan plan;
  plan.inputs = {Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Constant(1, 0.5)};  // x = 0, 0.5, 1
  EXPECT_TRUE(Valid("G[0,2] a", plan));
  EXPECT_FALSE(Valid("G[0,3] a", plan));  // position 3 is past H = 2
  EXPECT_TRUE(Valid("F[2,2] a", plan));
  EXPECT_FALSE(Valid("F[3,5] a", plan));
  EXPECT_TRUE(Valid("G[0,1] F[0,1] a", plan));
  EXPECT_FALSE(Valid("G[0,2] F[1,1] a", plan));
  VerifyResult r = VerifyPlan(LineSpec("G[1,3] a"), plan);
  ASSERT_FALSE(r.valid);
  EXPECT_EQ(r.message,
            "formula fails: 'G[1,3] a' fails at step 0: its window [1,3] reaches past the end of the plan (a plan "
            "without loop must settle a time bound within its steps)");
}

}  // namespace
}  // namespace idprtl
