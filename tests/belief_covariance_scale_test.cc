// Scale-free covariance tests (issue 25; spec-format.md, "Numerical tests on covariances are
// scale-free"): a state with a huge variance (never measured, or in other units) must not
// hide a small one that still changes. Each spec in tests/data/specs/scale/ states its truth,
// computed by numpy from the contract's recursion.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/covariance_tests.h"
#include "idprtl/emptiness.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::CommandResult;
using testing::RunCli;
using testing::SourcePath;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Problem Scale(const std::string& name) { return LoadSpec(SourcePath("tests/data/specs/scale/" + name)); }

// sqrt(h' S_k h) of the exact recursion (constant noise: every plan's covariance), k = 0..K.
std::vector<double> ExactSd(const Problem& pb, const Eigen::VectorXd& h, int K) {
  BeliefDynamics dyn(pb.system);
  Eigen::MatrixXd S = pb.initial.covariance, next;
  std::vector<double> sd{std::sqrt(h.dot(S * h))};
  for (int k = 0; k < K; ++k) {
    dyn.CovarianceStep(S, pb.initial.mean, &next);
    S = next;
    sd.push_back(std::sqrt(h.dot(S * h)));
  }
  return sd;
}

// The bound is below the exact sd of every step (here the exact sd is every plan's) and, where
// the recursion is slow, no longer stuck at its step-1 value.
void ExpectBoundBelowExact(const Problem& pb, int K) {
  const CovarianceLowerBound b = ComputeCovarianceLowerBound(pb);
  for (size_t i = 0; i < pb.atoms.size(); ++i) {
    const std::vector<double> exact = ExactSd(pb, pb.atoms[i].h, K);
    double best = INFINITY;
    for (int k = 1; k <= K; ++k) {
      best = std::min(best, exact[k]);
      const double lb = k <= static_cast<int>(b.at.size()) ? b.at[k - 1][i] : b.rest[i];
      EXPECT_LE(lb, exact[k]) << pb.atoms[i].name << " at step " << k;
    }
    EXPECT_LE(b.all[i], best) << pb.atoms[i].name << ": best sd over " << K << " steps";
  }
}

TEST(CovarianceScale, LowerBoundBelowExactWithUnmeasuredState) {
  ExpectBoundBelowExact(Scale("unmeasured_hides_falling.yaml"), 3000);
}

TEST(CovarianceScale, LowerBoundBelowExactBesideHugeVariance) {
  ExpectBoundBelowExact(Scale("huge_beside_weak.yaml"), 3000);
}

TEST(CovarianceScale, LowerBoundBelowExactInOtherUnits) {
  ExpectBoundBelowExact(Scale("millimetres_kilometres.yaml"), 3000);
}

// A known start (S0 = 0): the recursions from S0 and from 0 are one; the bound must follow
// the growth, not stop at its step-1 value, and prove `G target` infeasible.
TEST(CovarianceScale, LowerBoundFollowsAGrowingCovarianceFromAKnownStart) {
  const Problem pb = Scale("known_start_growing.yaml");
  ExpectBoundBelowExact(pb, 3000);
  const CovarianceLowerBound b = ComputeCovarianceLowerBound(pb);
  const std::vector<double> exact = ExactSd(pb, pb.atoms[0].h, 3000);
  ASSERT_GE(b.at.size(), 100u);
  EXPECT_NEAR(b.at[99][0], exact[100], 2e-6 * exact[100]);  // the exact sd (constant noise), less 1e-6
  EXPECT_GT(b.rest[0], 0.99 * exact[3000]);                  // and its limit beyond the stored steps
  EmptinessOptions o;
  o.time_budget_seconds = 60;
  const EmptinessResult r = CheckEmptiness(pb, o);
  EXPECT_EQ(r.status, EmptinessResult::Status::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
}

// The three feasible specs: the emptiness check must not prove them empty (a false
// `infeasible`), under mlo and closed_loop chances.
TEST(CovarianceScale, NoFalseProofOfEmptiness) {
  for (const char* name : {"unmeasured_hides_falling.yaml", "huge_beside_weak.yaml", "millimetres_kilometres.yaml"}) {
    const Problem pb = Scale(name);
    const EmptinessResult r = CheckEmptiness(pb);
    EXPECT_NE(r.status, EmptinessResult::Status::kEmpty) << name << ": " << r.proof_detail;
  }
}

TEST(CovarianceScale, NoFalseProofUnderClosedLoop) {
  std::string text = ReadText(SourcePath("tests/data/specs/scale/unmeasured_hides_falling.yaml"));
  text += "execution: {chance: closed_loop}\n";
  const Problem pb = ParseSpec(text, "closed_loop.yaml");
  const EmptinessResult r = CheckEmptiness(pb);
  EXPECT_NE(r.status, EmptinessResult::Status::kEmpty) << r.proof_detail;
}

// The false `feasible`: the 2-step hover loop keeps S22 growing towards 0.00995; G target fails
// from step 39 on. The order test must see x2's growth beside x1's variance of 1e12.
TEST(CovarianceScale, FirstLapOrderTestIsScaleFree) {
  const Eigen::MatrixXd S_l = Eigen::Vector2d(1e12, 1e-4).asDiagonal();
  Eigen::MatrixXd S_H = S_l;
  S_H(1, 1) = 1.01e-4;
  EXPECT_FALSE(LapStartsNoLessCertain(S_l, S_H));
  EXPECT_TRUE(LapStartsNoLessCertain(S_H, S_l));
  EXPECT_TRUE(LapStartsNoLessCertain(S_l, S_l));
}

TEST(CovarianceScale, VerifierRejectsHoverLoopThatLosesTheTarget) {
  const Problem pb = Scale("unmeasured_hides_growing.yaml");
  const PlanFile pf = ReadPlanFile(SourcePath("tests/data/plans/scale_hover_loop.json"));
  ASSERT_TRUE(pf.plan.has_value());
  const VerifyResult v = VerifyPlan(pb, *pf.plan);
  EXPECT_FALSE(v.valid) << v.message;
}

TEST(CovarianceScale, SolveNeverCallsTheGrowingSpecFeasible) {
  const CommandResult r = RunCli("solve " + SourcePath("tests/data/specs/scale/unmeasured_hides_growing.yaml") +
                                 " --quiet --time-limit 20 -o " + testing::TempDir() + "/p.json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;  // infeasible: constant noise, the bound is exact
  EXPECT_NE(r.out.find("infeasible"), std::string::npos) << r.out;
}

TEST(CovarianceScale, DefinitenessIsScaleFree) {
  const CommandResult r = RunCli("check " + SourcePath("tests/data/specs/scale/noise_spread_scales.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(IsPositiveDefiniteScaled(Eigen::Vector2d(1e4, 1e-9).asDiagonal()));
  EXPECT_TRUE(IsPositiveDefiniteScaled(Eigen::Vector2d(1e-300, 1e300).asDiagonal()));
  Eigen::Matrix2d singular;
  singular << 1e8, 1e-1, 1e-1, 1e-10;  // correlation 1: singular
  EXPECT_FALSE(IsPositiveDefiniteScaled(singular));
  Eigen::Matrix2d not_psd;
  not_psd << 1e8, 2e-1, 2e-1, 1e-10;  // correlation 2
  EXPECT_FALSE(IsPositiveSemidefiniteScaled(not_psd));
  EXPECT_TRUE(IsPositiveSemidefiniteScaled(Eigen::Vector2d(1e12, 0).asDiagonal()));
}

TEST(CovarianceScale, ScaledChangeSeesTheSmallState) {
  const Eigen::MatrixXd a = Eigen::Vector2d(1e12, 1e-4).asDiagonal();
  Eigen::MatrixXd b = a;
  b(1, 1) = 2e-4;
  EXPECT_GT(ScaledChange(b, a), 0.4);
  EXPECT_EQ(ScaledChange(a, a), 0.0);
  // A change of units leaves it unchanged.
  const Eigen::Matrix2d T = Eigen::Vector2d(1e-3, 1e3).asDiagonal();
  EXPECT_NEAR(ScaledChange(T * b * T, T * a * T), ScaledChange(b, a), 1e-12);
}

// Advice that is true: BMC is exact, the emptiness check's run exists only within the
// verifier's tolerances, so raising the bound is not the advice.
TEST(CovarianceScale, UnknownOnlyWithinToleranceDoesNotAdviseADeeperBound) {
  const CommandResult r = RunCli("solve " + SourcePath("tests/data/specs/scale/only_within_tolerance.yaml") +
                                 " --quiet -o " + testing::TempDir() + "/tol.json");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("only within the verifier's tolerances"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("raise --max-bound"), std::string::npos) << r.out;
}

// MLO specs need not be stabilizable: the steering uses the discounted LQR (SteeringRiccati)
// where the DARE has no stabilizing solution; never an internal error.
TEST(CovarianceScale, NotStabilizableUnderMloSolves) {
  const CommandResult r = RunCli("solve " + SourcePath("tests/data/specs/scale/not_stabilizable_mlo.yaml") +
                                 " --quiet --time-limit 30 -o " + testing::TempDir() + "/ns.json");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const Problem pb = Scale("not_stabilizable_mlo.yaml");
  double gamma = 0;
  EXPECT_FALSE(SolveDiscreteRiccati(pb.system.A, pb.system.B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1)));
  const auto P = SteeringRiccati(pb.system.A, pb.system.B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1), &gamma);
  ASSERT_TRUE(P.has_value());
  EXPECT_LT(gamma, 1.0);
  // The discounted gain still stabilizes what the input can move (x2).
  const Eigen::MatrixXd K = LqrGain(gamma * pb.system.A, gamma * pb.system.B, Eigen::MatrixXd::Identity(1, 1), *P);
  EXPECT_LT(std::abs(1.0 - 0.5 * K(0, 1)), 1.0);
}

// The belief stepping stones (issue 25 item 6): the small stones hold at no belief from step 9
// on (numpy: sd 0.1335 at step 9 against 0.1216 needed), and the goal is more than 8 steps
// away. The covariance bound indexed by the steps at which a subformula stops holding
// anywhere (2 levels, k* = 9) proves it; the index by value (up to 48 levels) had not in 120 s.
TEST(CovarianceScale, BeliefSteppingStonesProved) {
  const Problem pb = Scale("belief_stepping_stones.yaml");
  EmptinessOptions o;
  o.time_budget_seconds = 60;
  const EmptinessResult r = CheckEmptiness(pb, o);
  ASSERT_EQ(r.status, EmptinessResult::Status::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
  EXPECT_NE(r.proof_detail.find("counts steps up to 9 in 2 levels"), std::string::npos) << r.proof_detail;
  EXPECT_NE(r.proof_detail.find("`stone2` holds at no belief from step 9 on"), std::string::npos) << r.proof_detail;
  // Without the step index the coarse product has a run: the proof needs the steps.
  o.index_by_step = false;
  const EmptinessResult coarse = CheckEmptiness(pb, o);
  EXPECT_EQ(coarse.status, EmptinessResult::Status::kNonEmpty);
  EXPECT_TRUE(coarse.complete);
}

// The solve reports the proof with its tag: the proof runs beside the convex stage, which on
// its first path could take the whole time limit.
TEST(CovarianceScale, BeliefSteppingStonesSolveInfeasible) {
  const CommandResult r =
      RunCli("solve " + SourcePath("tests/data/specs/scale/belief_stepping_stones.yaml") + " --quiet --threads 2 --time-limit 60");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("[proof: covariance-lower-bound"), std::string::npos) << r.out;
}

// With one thread there is no proof thread: the first path's convex stage took the whole time
// limit, and the solve was `unknown` at every limit. Until the check has run, a convex stage
// leaves two of the check's shares (here 2 s each: it stops at 16 s), then the check runs, and
// the proof is found.
TEST(CovarianceScale, BeliefSteppingStonesSolveInfeasibleWithOneThread) {
  const CommandResult r =
      RunCli("solve " + SourcePath("tests/data/specs/scale/belief_stepping_stones.yaml") + " --threads 1 --time-limit 20");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("[proof: covariance-lower-bound"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("proof found (after the convex stage's share of the time)"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace idprtl
