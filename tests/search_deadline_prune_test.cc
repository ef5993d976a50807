// Pruning the Sparse-RRT by deadlines (src/search/deadline_prune.h, docs/time_bounds.md): the
// deadlines a timed formula forces at step 0, the bound "cannot reach the region by the
// deadline" against the exact reachable intervals of scalar systems, and the search dropping
// vertices that cannot meet the deadline.

#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "idprtl/bmc.h"
#include "idprtl/search.h"
#include "idprtl/verify.h"
#include "search/deadline_prune.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::fsearch::DeadlinePrune;

std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// x+ = a x + b u, u in [ulo, uhi], x in [-50, 50], goal [g1, g2].
Problem Scalar(double a, double b, double ulo, double uhi, double g1, double g2, const std::string& formula) {
  return testing::SpecFromText(
      "name: scalar\nsystem:\n  A: [[" + Num(a) + "]]\n  B: [[" + Num(b) + "]]\n  C: [[1]]\n"
      "  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
      "  input_bounds: {lower: [" + Num(ulo) + "], upper: [" + Num(uhi) + "]}\n"
      "  state_bounds: {lower: [-50], upper: [50]}\n"
      "initial:\n  mean: [0]\n  covariance: [[0.0001]]\n"
      "predicates:\n  goal: {box: {x0: [" + Num(g1) + ", " + Num(g2) + "]}}\n  other: {box: {x0: [-3, -2]}}\n"
      "formula: \"" + formula + "\"\n");
}

TEST(DeadlinePrune, CollectsTheDeadlinesForcedAtStepZero) {
  struct Case {
    const char* formula;
    std::vector<int> deadlines;
  };
  for (const Case& c : {Case{"F[0,3] goal", {3}}, Case{"F[0,3] goal & F[2,9] other", {3, 9}},
                        Case{"!other U[0,7] goal", {7}}, Case{"G[2,5] goal", {2}},
                        Case{"F[0,1] F[1,2] goal", {3}}, Case{"F goal", {}},
                        Case{"F[0,3] goal | F[0,4] other", {}}, Case{"G F[0,6] goal", {6}}}) {
    const DeadlinePrune d(Scalar(1, 1, -1, 1, 3.5, 10, c.formula));
    std::vector<int> got;
    for (int i = 0; i < d.size(); ++i) got.push_back(d.deadline(i));
    EXPECT_EQ(got, c.deadlines) << c.formula;
  }
}

TEST(DeadlinePrune, PrunesExactlyWhereTheRegionIsOutOfReachOnScalarSystems) {
  // In one dimension, without state bounds in the way, the per-face bound is exact: the means
  // reachable in r steps from x form [a^r x + lo_r, a^r x + hi_r].
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int pruned = 0, kept = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double a = 0.8 + 0.4 * U(rng), b = 0.5 + U(rng), ulo = -U(rng), uhi = 0.2 + U(rng);
    const double g1 = -5 + 15 * U(rng), g2 = g1 + 0.2 + 2 * U(rng);
    const int hi = 1 + static_cast<int>(10 * U(rng));
    const DeadlinePrune d(Scalar(a, b, ulo, uhi, g1, g2, "F[0," + std::to_string(hi) + "] goal"));
    ASSERT_EQ(d.size(), 1);
    const double x = -5 + 15 * U(rng);
    const int depth = static_cast<int>((hi + 2) * U(rng));
    double lo = x, up = x;
    bool reach = g1 <= x && x <= g2 && depth <= hi;  // (the vertex itself: Met)
    double margin = reach ? std::min(x - g1, g2 - x) : std::max(g1 - x, x - g2);
    for (int r = 1; r <= hi - depth; ++r) {
      lo = a * lo + b * ulo;
      up = a * up + b * uhi;
      const double gap = std::max(g1 - up, lo - g2);  // < 0: the intervals overlap
      reach = reach || gap < 0;
      margin = std::min(margin, std::abs(gap));
    }
    if (margin < 1e-6) continue;  // (on the boundary the tolerances decide)
    const unsigned met = d.Met(Eigen::VectorXd::Constant(1, x), depth);
    const bool prunes = d.Prunes(met, Eigen::VectorXd::Constant(1, x), depth);
    EXPECT_EQ(prunes, !reach) << "trial " << trial << " x " << x << " depth " << depth << " hi " << hi;
    (prunes ? pruned : kept) += 1;
  }
  EXPECT_GT(pruned, 30);
  EXPECT_GT(kept, 30);
}

TEST(DeadlinePrune, TheSearchDropsVerticesThatCannotMeetTheDeadline) {
  // The goal is 4 steps away at full input: with the deadline at step 5 the search drops the
  // vertices that dawdle, and without the deadline it drops none.
  const Problem timed = Scalar(1, 1, -1, 1, 3.5, 10, "F[0,5] goal");
  const Problem untimed = UntimedProblem(timed);
  DiscretePlanner planner(untimed);
  const DiscretePlanner::Result p = planner.Next();
  ASSERT_TRUE(p.has_path());
  FeasibilitySearch search(untimed);
  FeasibilitySearch::Options o;
  o.time_budget = 10;
  o.reuse_trees = false;
  int pruned = 0, met = 0, found = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    o.seed = seed;
    o.deadlines = &timed;
    const FeasibilitySearch::Result r = search.Search(*p.path, o);
    pruned += r.deadline_pruned;
    if (r.plan) {
      ++found;
      if (VerifyPlan(timed, *r.plan).valid) ++met;
    }
    o.deadlines = nullptr;
    EXPECT_EQ(search.Search(*p.path, o).deadline_pruned, 0);
  }
  EXPECT_GT(pruned, 0);
  EXPECT_GT(found, 0);
  EXPECT_GT(met, 0);
}

}  // namespace
}  // namespace idprtl
