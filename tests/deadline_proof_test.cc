// Proofs of a missed deadline (include/idprtl/deadline_proof.h, docs/time_bounds.md): a
// deadline one step short of the fewest steps is proved missed (`minimum-time`) and one step
// more has a verified plan; a chance atom needed at a step whose covariance lower bound
// excludes it is proved (`covariance-lower-bound`) and one step earlier has a plan; on random
// scalar systems the proof agrees with the exact reachable intervals, and every deadline it
// does not refute has a verified plan.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "idprtl/belief.h"
#include "idprtl/deadline_proof.h"
#include "idprtl/interrupt.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SpecFromText;

// x+ = a x + b u (1-D), |u| bounds, the workspace [L, U], a goal box and a tight box.
struct Scalar {
  double a = 1.0, b = 1.0, ulo = -1.0, uhi = 1.0, L = -10.0, U = 10.0, x0 = 0.0;
  double g1 = 3.5, g2 = 10.0;
  double R = 1e-4, W = 0.01, S0 = 1e-4;
  std::string formula = "F[0,3] goal";
};

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

Problem Make(const Scalar& c) {
  const std::string yaml =
      "name: scalar\n"
      "system:\n"
      "  states: [x]\n"
      "  A: [[" + Num(c.a) + "]]\n"
      "  B: [[" + Num(c.b) + "]]\n"
      "  C: [[1]]\n"
      "  disturbance: [[" + Num(c.R) + "]]\n"
      "  noise: [[" + Num(c.W) + "]]\n"
      "  input_bounds: {lower: [" + Num(c.ulo) + "], upper: [" + Num(c.uhi) + "]}\n"
      "  state_bounds: {lower: [" + Num(c.L) + "], upper: [" + Num(c.U) + "]}\n"
      "initial:\n"
      "  mean: [" + Num(c.x0) + "]\n"
      "  covariance: [[" + Num(c.S0) + "]]\n"
      "predicates:\n"
      "  goal: {box: {x: [" + Num(c.g1) + ", " + Num(c.g2) + "]}}\n"
      "  tight: {box: {x: [-0.5, 0.5]}}\n"
      "formula: \"" + c.formula + "\"\n";
  return SpecFromText(yaml);
}

Plan PlanOf(const Problem& pb, const std::vector<double>& u) {
  Plan plan;
  for (double v : u) plan.inputs.push_back(Eigen::VectorXd::Constant(1, v));
  plan.beliefs = SimulatePlan(pb, plan.inputs);
  return plan;
}

TEST(MinimumTime, ADeadlineOneStepShortIsProvedAndOneStepMoreHasAVerifiedPlan) {
  // From 0 with |u| <= 1 the goal x >= 3.5 needs 4 steps.
  Scalar c;
  c.formula = "F[0,3] goal";
  const Problem short_by_one = Make(c);
  const DeadlineProof p = ProveMissedDeadline(short_by_one);
  ASSERT_TRUE(p.proved) << p.message;
  EXPECT_EQ(p.proof, "minimum-time");
  EXPECT_EQ(p.proof_detail.rfind("F[0,3] goal: `goal` cannot be reached before step 4 (fewest steps 4 > 3", 0), 0u)
      << p.proof_detail;
  Synthesizer::Options o;
  o.time_limit = 20;
  const Synthesizer::Result r = Synthesizer(short_by_one, o).Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.proof, "minimum-time");
  EXPECT_EQ(r.proof_detail, p.proof_detail);

  c.formula = "F[0,4] goal";
  const Problem in_time = Make(c);
  const DeadlineProof q = ProveMissedDeadline(in_time);
  EXPECT_FALSE(q.proved) << q.proof_detail;
  EXPECT_TRUE(VerifyPlan(in_time, PlanOf(in_time, {1, 1, 1, 1})).valid);
  const Synthesizer::Result s = Synthesizer(in_time, o).Solve();
  ASSERT_EQ(s.status, Synthesizer::Status::kFeasible) << s.message;
  ASSERT_TRUE(s.plan);
  EXPECT_TRUE(VerifyPlan(in_time, *s.plan).valid);
}

TEST(MinimumTime, TheOperatorsForcedAtStepZeroAreRefutedTheirOwnWay) {
  Scalar c;
  struct Case {
    const char* formula;
    bool proved;
  };
  for (const Case& k : {Case{"!tight U[0,3] goal", true}, Case{"!tight U[0,4] goal", false},
                        Case{"G[3,6] goal", true}, Case{"G[4,6] goal", false},
                        Case{"F[0,1] F[1,2] goal", true}, Case{"F[0,1] F[1,3] goal", false},
                        Case{"F[0,3] goal | F[0,2] (goal & tight)", true}, Case{"F[0,3] goal | F[0,4] goal", false},
                        Case{"tight & F[0,3] goal", true}, Case{"G (F[0,3] goal)", true},
                        Case{"F[0,20] G[0,3] goal", false},
                        // Untimed parts alone are not claimed (the emptiness check's job).
                        Case{"F (goal & tight)", false}, Case{"goal", false}}) {
    c.formula = k.formula;
    const Problem pb = Make(c);
    const DeadlineProof p = ProveMissedDeadline(pb);
    EXPECT_EQ(p.proved, k.proved) << k.formula << ": " << p.proof_detail << p.message;
    if (p.proved) EXPECT_EQ(p.proof, "minimum-time") << k.formula;
  }
}

TEST(CovarianceLowerBoundByStep, AnAtomNeededAtAStepItsCovarianceExcludesIsProved) {
  // Almost no measurement: the variance grows by R = 0.01 a step, and `tight` (|x| <= 0.5)
  // needs q sd < 0.5, sd < 0.304: it holds at the initial mean up to step 9, never at 10.
  Scalar c;
  c.R = 0.01;
  c.W = 1e6;
  c.formula = "G[10,10] tight";
  const Problem pb = Make(c);
  const DeadlineProof p = ProveMissedDeadline(pb);
  ASSERT_TRUE(p.proved) << p.message;
  EXPECT_EQ(p.proof, "covariance-lower-bound");
  EXPECT_EQ(p.proof_detail.rfind("G[10,10] tight: `tight` cannot hold at step 10: with the covariance lower bound", 0),
            0u)
      << p.proof_detail;
  Synthesizer::Options o;
  o.time_limit = 20;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");

  c.formula = "G[9,9] tight";
  const Problem earlier = Make(c);
  EXPECT_FALSE(ProveMissedDeadline(earlier).proved);
  EXPECT_TRUE(VerifyPlan(earlier, PlanOf(earlier, std::vector<double>(9, 0.0))).valid);
}

// The means reachable from x0 in exactly s steps of x+ = a x + b u inside [L, U]: an
// interval, exactly, for a > 0 and b > 0.
struct Interval {
  double lo, hi;
  bool empty() const { return lo > hi; }
};
std::vector<Interval> ReachableIntervals(const Scalar& c, int steps) {
  std::vector<Interval> out{{c.x0, c.x0}};
  for (int s = 1; s <= steps; ++s) {
    const Interval& r = out.back();
    Interval n{c.a * r.lo + c.b * c.ulo, c.a * r.hi + c.b * c.uhi};
    n.lo = std::max(n.lo, c.L);
    n.hi = std::min(n.hi, c.U);
    if (r.empty()) n = r;
    out.push_back(n);
  }
  return out;
}

// Inputs that bring the mean from x0 to `target` in exactly s steps inside [L, U] (the
// intervals above, walked back): a plan for the deadline.
std::vector<double> InputsTo(const Scalar& c, const std::vector<Interval>& R, int s, double target) {
  std::vector<double> xs(s + 1);
  xs[s] = target;
  for (int k = s; k >= 1; --k) {
    // x[k-1] in R[k-1] with a x[k-1] + b u = x[k], u in [ulo, uhi].
    const double lo = std::max(R[k - 1].lo, (xs[k] - c.b * c.uhi) / c.a);
    const double hi = std::min(R[k - 1].hi, (xs[k] - c.b * c.ulo) / c.a);
    xs[k - 1] = 0.5 * (lo + hi);
  }
  xs[0] = c.x0;
  std::vector<double> u;
  for (int k = 0; k < s; ++k) u.push_back(std::clamp((xs[k + 1] - c.a * xs[k]) / c.b, c.ulo, c.uhi));
  return u;
}

TEST(MinimumTime, AgreesWithTheExactReachableIntervalsOnRandomScalarSystems) {
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  int proved = 0, planned = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Scalar c;
    c.a = 0.8 + 0.4 * U01(rng);
    c.b = 0.5 + U01(rng);
    c.ulo = -U01(rng);
    c.uhi = 0.2 + U01(rng);
    c.L = -5.0;
    c.U = 6.0 + 6.0 * U01(rng);
    c.x0 = -1.0 + 2.0 * U01(rng);
    c.g1 = 1.0 + 6.0 * U01(rng);
    c.g2 = c.g1 + 0.5 + 3.0 * U01(rng);
    const int deadline = 1 + static_cast<int>(U01(rng) * 12);  // (F[0,0] goal is the untimed `goal`)
    c.formula = "F[0," + std::to_string(deadline) + "] goal";
    const Problem pb = Make(c);
    const DeadlineProof p = ProveMissedDeadline(pb);
    const std::vector<Interval> R = ReachableIntervals(c, deadline);
    // The goal's relaxation with sd 0 is [g1, g2]; with the exact sd it is narrower. Steps at
    // which the reachable interval meets [g1, g2] with room to spare (so that no tolerance
    // decides) and where it misses it by as much.
    bool clearly_reachable = false, clearly_not = true;
    int at = -1;
    for (int s = 0; s <= deadline; ++s) {
      const double lo = std::max(R[s].lo, c.g1), hi = std::min(R[s].hi, c.g2);
      if (hi - lo > 0.3 && !clearly_reachable) clearly_reachable = true, at = s;
      if (hi - lo > -1e-3) clearly_not = false;
    }
    SCOPED_TRACE(c.formula + " a=" + Num(c.a) + " b=" + Num(c.b) + " u in [" + Num(c.ulo) + "," + Num(c.uhi) +
                 "] U=" + Num(c.U) + " x0=" + Num(c.x0) + " goal [" + Num(c.g1) + "," + Num(c.g2) + "]: " +
                 p.proof_detail + p.message);
    if (clearly_not) {
      EXPECT_TRUE(p.proved);
      EXPECT_EQ(p.proof, "minimum-time");
    }
    if (p.proved) {
      ++proved;
      EXPECT_FALSE(clearly_reachable);
    }
    if (clearly_reachable) {
      // A plan exists (the mean in the middle of the reachable part of the goal, sd ~ 0.1):
      // it verifies, and the proof was not claimed.
      const double lo = std::max(R[at].lo, c.g1), hi = std::min(R[at].hi, c.g2);
      const Plan plan = PlanOf(pb, InputsTo(c, R, at, 0.5 * (lo + hi)));
      const VerifyResult v = VerifyPlan(pb, plan);
      EXPECT_TRUE(v.valid) << v.message;
      if (v.valid) ++planned;
      EXPECT_FALSE(p.proved);
    }
  }
  // Both sides occur (the generator is not degenerate).
  EXPECT_GT(proved, 10);
  EXPECT_GT(planned, 10);
}

TEST(MinimumTime, StopsWhenTheStopFlagIsRaised) {
  Scalar c;
  c.formula = "F[0,3] goal";
  std::atomic<bool> stop{true};
  DeadlineProofOptions o;
  o.stop = &stop;
  EXPECT_THROW(ProveMissedDeadline(Make(c), o), Interrupted);
}

}  // namespace
}  // namespace idprtl
