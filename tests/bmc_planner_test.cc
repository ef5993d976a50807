// The discrete layer on hand-made problems: what the one-step abstraction allows and
// excludes, loops, blocking, minimization, the quadrotor example.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>
#include <string>

#include "bmc/explicit_first_path.h"
#include "idprtl/abstraction.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/ltl.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SourcePath;
using testing::SpecFromText;

// A 1-D single integrator x' = x + u, |u| <= umax, on [0, 10], with point initial belief
// unless a variance is given.
std::string Line(const std::string& predicates, const std::string& formula, double x0,
                 double umax = 1.0, double variance = 0.0) {
  return "name: line\n"
         "system:\n"
         "  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n"
         "  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
         "  input_bounds: {lower: [" +
         std::to_string(-umax) + "], upper: [" + std::to_string(umax) +
         "]}\n"
         "  state_bounds: {lower: [0], upper: [10]}\n"
         "initial:\n  mean: [" +
         std::to_string(x0) + "]\n  covariance: [[" + std::to_string(variance) +
         "]]\n"
         "predicates:\n" +
         predicates + "formula: \"" + formula + "\"\n";
}

bool Contains(const std::vector<int>& set, int node) {
  return std::find(set.begin(), set.end(), node) != set.end();
}

bool HoldsOn(const Problem& p, const std::vector<std::vector<int>>& sets, std::optional<int> loop) {
  return HoldsOnLasso(p.formula, static_cast<int>(sets.size()), loop, LeafLevel::kStateSubformulas,
                      [&](int node, int k) {
                        if (p.formula.node(node).kind == NodeKind::kTrue) return true;
                        return Contains(sets[k], node);
                      });
}

// The path satisfies the formula on its labels and on its required sets, Req ⊆ label.
void ExpectValidPath(const Problem& p, const AbstractPath& path) {
  ASSERT_EQ(path.labels.size(), path.required.size());
  ASSERT_GE(path.size(), 1);
  EXPECT_TRUE(HoldsOn(p, path.labels, path.loop));
  EXPECT_TRUE(HoldsOn(p, path.required, path.loop));
  for (int k = 0; k < path.size(); ++k)
    for (int node : path.required[k]) EXPECT_TRUE(Contains(path.labels[k], node));
  if (path.loop) {
    EXPECT_GE(*path.loop, 1);
    EXPECT_LT(*path.loop, path.size());
  }
  for (int k = 2; k < path.size(); ++k) EXPECT_NE(path.labels[k], path.labels[k - 1]);
}

int Node(const Problem& p, const std::string& predicate) {
  return p.predicates[p.PredicateIndex(predicate)].node;
}

DiscretePlanner::Options Bounded(int max_bound, int initial = 1, double growth = 2.0) {
  DiscretePlanner::Options o;
  o.max_bound = max_bound;
  o.initial_bound = initial;
  o.growth = growth;
  o.time_budget_seconds = 30;
  return o;
}

// The hand-made problems below run twice: with the explicit first path (the default) and with
// Z3 from the first call. Both must give the same verdicts.
class DiscretePlannerBothWays : public ::testing::TestWithParam<bool> {
 protected:
  DiscretePlanner::Options WithMode(DiscretePlanner::Options o) const {
    o.explicit_first_path = GetParam();
    return o;
  }
};
INSTANTIATE_TEST_SUITE_P(FirstPath, DiscretePlannerBothWays, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "Explicit" : "Z3";
                         });

TEST(DiscretePlannerOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(DiscretePlanner::Options().IsValid(&error)) << error;
}

TEST(DiscretePlannerOptions, InvalidFieldsAreNamed) {
  std::string error;
  DiscretePlanner::Options o;
  o.initial_bound = 30;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "initial_bound: must be in [0, max_bound = 20], got 30");
  o = {};
  o.growth = 0.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "growth: must be a finite number >= 1");
  o = {};
  o.max_bound = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "max_bound: must be >= 0, got -1");
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "F a", 5));
  EXPECT_THROW(DiscretePlanner(p, o), std::invalid_argument);
}

TEST_P(DiscretePlannerBothWays, ThinWallIsJumpedInOneStep) {
  // Left of the wall is {!wall}, right of it {!wall, goal}; a step of 1 jumps the 0.2 wall.
  // (The goal box reaches past the workspace so that no point on the right, not even x = 10,
  // has the label {!wall}: that cell is exactly [0, 4.9).)
  Problem p = SpecFromText(Line("  wall: {box: {x0: [4.9, 5.1]}}\n  goal: {box: {x0: [5.1, 12]}}\n",
                                "G !wall & F goal", 1.0));
  DiscretePlanner planner(p, WithMode(Bounded(8)));
  DiscretePlanner::Result r = planner.Next();
  ASSERT_EQ(r.status, DiscretePlanner::Status::kPath) << r.message;
  ExpectValidPath(p, *r.path);
  const int goal = Node(p, "goal");
  bool reaches_goal = false;
  for (const auto& cell : r.path->labels) reaches_goal |= Contains(cell, goal);
  EXPECT_TRUE(reaches_goal);
}

TEST_P(DiscretePlannerBothWays, ThickWallCannotBeCrossed) {
  Problem p = SpecFromText(
      Line("  wall: {box: {x0: [4, 6]}}\n  goal: {box: {x0: [6, 12]}}\n", "G !wall & F goal", 1.0));
  DiscretePlanner planner(p, WithMode(Bounded(16)));
  DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
  EXPECT_EQ(r.bound, 16);
}

TEST_P(DiscretePlannerBothWays, DisjointGloballyAndEventuallyHaveNoPathAtAnyBound) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [0, 4]}}\n  b: {box: {x0: [6, 10]}}\n", "G a & F b", 2.0));
  for (int max_bound : {0, 1, 3, 8, 24}) {
    DiscretePlanner planner(p, WithMode(Bounded(max_bound, std::min(1, max_bound), 1.0)));
    DiscretePlanner::Result r = planner.Next();
    EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
    EXPECT_EQ(r.bound, max_bound);
    EXPECT_FALSE(r.has_path());
  }
}

TEST_P(DiscretePlannerBothWays, InitialLabelUsesTheInitialCovariance) {
  // The mean 1.5 is inside a = [1, 2], but with variance 1 the chance atom fails at b_0:
  // a propositional formula can then never hold, whatever the bound.
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "a", 1.5, 1.0, 1.0));
  DiscretePlanner planner(p, WithMode(Bounded(6)));
  EXPECT_TRUE(planner.initial_label().empty() || !Contains(planner.initial_label(), Node(p, "a")));
  DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted);
  EXPECT_TRUE(r.no_path_at_any_bound);

  Problem certain = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "a", 1.5));
  DiscretePlanner planner2(certain, WithMode(Bounded(6)));
  DiscretePlanner::Result r2 = planner2.Next();
  ASSERT_EQ(r2.status, DiscretePlanner::Status::kPath);
  ExpectValidPath(certain, *r2.path);
  EXPECT_EQ(r2.path->required[0], std::vector<int>{Node(certain, "a")});
}

TEST_P(DiscretePlannerBothWays, FirstTransitionStartsAtTheInitialMean) {
  // From x0 = 0.5 with |u| <= 1 the first step reaches at most 1.5 < 2: the cell b = (2, 3)
  // needs two steps, although the initial label {} is also the label of points near b.
  Problem p = SpecFromText(Line("  b: {box: {x0: [2, 3]}}\n", "F b", 0.5));
  DiscretePlanner planner(p, WithMode(Bounded(8, 1, 1.0)));
  DiscretePlanner::Result r = planner.Next();
  ASSERT_EQ(r.status, DiscretePlanner::Status::kPath) << r.message;
  EXPECT_EQ(r.bound, 2);
  EXPECT_EQ(r.path->size(), 3);  // {} at m0, {} elsewhere, {b}
  ExpectValidPath(p, *r.path);
}

TEST_P(DiscretePlannerBothWays, InfinitelyOftenTwoRegionsNeedsALoop) {
  Problem p = SpecFromText(
      Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [3, 4]}}\n", "G F a & G F b", 5.0));
  DiscretePlanner planner(p, WithMode(Bounded(12)));
  DiscretePlanner::Result r = planner.Next();
  ASSERT_EQ(r.status, DiscretePlanner::Status::kPath) << r.message;
  ExpectValidPath(p, *r.path);
  ASSERT_TRUE(r.path->loop.has_value());
  bool a_in_loop = false, b_in_loop = false;
  for (int k = *r.path->loop; k < r.path->size(); ++k) {
    a_in_loop |= Contains(r.path->required[k], Node(p, "a"));
    b_in_loop |= Contains(r.path->required[k], Node(p, "b"));
  }
  EXPECT_TRUE(a_in_loop);
  EXPECT_TRUE(b_in_loop);
}

TEST_P(DiscretePlannerBothWays, EventuallyAlwaysHomeIsAOneCellSelfLoop) {
  Problem p = SpecFromText(Line("  home: {box: {x0: [1, 2]}}\n", "F G home", 5.0));
  DiscretePlanner planner(p, WithMode(Bounded(12)));
  DiscretePlanner::Result r = planner.Next();
  ASSERT_EQ(r.status, DiscretePlanner::Status::kPath) << r.message;
  ExpectValidPath(p, *r.path);
  ASSERT_TRUE(r.path->loop.has_value());
  EXPECT_EQ(*r.path->loop, r.path->size() - 1);
  EXPECT_EQ(r.path->required.back(), std::vector<int>{Node(p, "home")});
  for (int k = 0; k + 1 < r.path->size(); ++k) EXPECT_TRUE(r.path->required[k].empty());
}

TEST_P(DiscretePlannerBothWays, SelfLoopNeedsAStepThatStaysInTheCell) {
  // The home region (1, 1.0001) is thinner than nothing: a step can stay in it with u = 0,
  // but a region no step can stay in has no self loop. With A = 2 (x' = 2x + u, |u| <= 0.1)
  // the point set {x : 1 < x < 1.01} maps to (1.9, 2.12): no mean stays, so F G home fails.
  const std::string spec =
      "name: unstable\n"
      "system:\n  A: [[2]]\n  B: [[1]]\n  C: [[1]]\n  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
      "  input_bounds: {lower: [-0.1], upper: [0.1]}\n  state_bounds: {lower: [-10], upper: [10]}\n"
      "initial:\n  mean: [1.005]\n  covariance: [[0]]\n"
      "predicates:\n  home: {box: {x0: [1, 1.01]}}\n"
      "formula: \"F G home\"\n";
  Problem p = SpecFromText(spec);
  DiscretePlanner planner(p, WithMode(Bounded(10, 1, 1.0)));
  DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
}

TEST_P(DiscretePlannerBothWays, BlockingALassoChangesTheNextAnswer) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [7, 8]}}\n", "F a | F b", 5.0));
  DiscretePlanner planner(p, WithMode(Bounded(8)));
  DiscretePlanner::Result first = planner.Next();
  ASSERT_TRUE(first.has_path());
  DiscretePlanner::Result again = planner.Next();
  ASSERT_TRUE(again.has_path());
  planner.Block(Counterexample::ExactLasso(*first.path));
  DiscretePlanner::Result second = planner.Next();
  ASSERT_TRUE(second.has_path()) << second.message;
  ExpectValidPath(p, *second.path);
  EXPECT_TRUE(second.path->labels != first.path->labels || second.path->loop != first.path->loop);
  EXPECT_GE(second.bound, first.bound);
}

TEST(DiscretePlanner, BlockedLassoDoesNotComeBackWithStutteringOrUnrolling) {
  // Only one lasso exists up to bound 3; after blocking it, larger bounds must not bring it
  // back with stutters, an unrolled loop or a rotated loop start.
  Problem p = SpecFromText(Line("  home: {box: {x0: [4, 6]}}\n", "G home", 5.0));
  DiscretePlanner planner(p, Bounded(12, 1, 1.0));
  DiscretePlanner::Result first = planner.Next();
  ASSERT_TRUE(first.has_path()) << first.message;
  planner.Block(Counterexample::ExactLasso(*first.path));
  for (int i = 0; i < 6; ++i) {
    DiscretePlanner::Result r = planner.Next();
    if (!r.has_path()) {
      EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted);
      break;
    }
    ExpectValidPath(p, *r.path);
    EXPECT_FALSE(r.path->labels == first.path->labels && r.path->loop == first.path->loop);
    planner.Block(Counterexample::ExactLasso(*r.path));
  }
}

TEST(DiscretePlanner, BlockingAPrefixExcludesAllItsSuperPaths) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [8, 9]}}\n", "F a | F b", 5.0));
  const int a = Node(p, "a");
  DiscretePlanner planner(p, Bounded(12));
  DiscretePlanner::Result first = planner.Next();
  ASSERT_TRUE(first.has_path()) << first.message;
  ExpectValidPath(p, *first.path);
  // The first cell that requires a or b: block reaching it with these requirements.
  int j = 0;
  while (j < first.path->size() && first.path->required[j].empty()) ++j;
  ASSERT_LT(j, first.path->size());
  const std::vector<std::vector<int>> failed(first.path->required.begin(),
                                             first.path->required.begin() + j + 1);
  planner.Block(Counterexample::Prefix(*first.path, j));
  int seen = 0;
  for (int i = 0; i < 8; ++i) {
    DiscretePlanner::Result r = planner.Next();
    if (!r.has_path()) break;
    ++seen;
    ExpectValidPath(p, *r.path);
    // No later path requires at least the failed sets on its first j + 1 cells.
    bool contains_all = r.path->size() > j;
    for (int t = 0; t <= j && contains_all; ++t)
      for (int node : failed[t]) contains_all &= Contains(r.path->required[t], node);
    EXPECT_FALSE(contains_all) << "path " << i;
    planner.Block(Counterexample::ExactLasso(*r.path));
  }
  EXPECT_GT(seen, 0);  // the other disjunct remains
  (void)a;
}

// Consecutive equal required sets merged, as synthesis merges them before the search.
std::vector<std::vector<int>> MergedRequired(const AbstractPath& path, int last) {
  std::vector<std::vector<int>> out;
  for (int k = 0; k <= last; ++k)
    if (out.empty() || k == last || path.required[k] != out.back()) out.push_back(path.required[k]);
  return out;
}

TEST(DiscretePlanner, ABlockedMergedPrefixIsNotProposedAgainWithOtherLabels) {
  // From x = 5 (inside the thin c) a step of up to 4 reaches b directly or through the
  // unlabelled cell: [{c}, {b}] and [{c}, {}, {b}] both ask the search for "{} then {b}" once
  // merged. After a prefix block of one of them, neither may come back (issue 13 item 5).
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [8, 9]}}\n"
                                "  c: {box: {x0: [4.9, 5.1]}}\n",
                                "F b & (F a | G !c)", 5.0, 4.0));
  const int b = Node(p, "b");
  DiscretePlanner planner(p, Bounded(10));
  std::vector<std::vector<std::vector<int>>> blocked;
  int proposals = 0;
  for (int i = 0; i < 30; ++i) {
    DiscretePlanner::Result r = planner.Next();
    if (!r.has_path()) break;
    ++proposals;
    ExpectValidPath(p, *r.path);
    const AbstractPath& path = *r.path;
    int j = 0;
    while (j < path.size() && !Contains(path.required[j], b)) ++j;
    if (j == path.size()) {
      planner.Block(Counterexample::ExactLasso(path));
      continue;
    }
    const std::vector<std::vector<int>> merged = MergedRequired(path, j);
    for (const auto& earlier : blocked) EXPECT_NE(merged, earlier) << "proposal " << i;
    blocked.push_back(merged);
    planner.Block(Counterexample::Prefix(path, j));
  }
  // Blocked position by position only (before issue 13's follow-up), [{}, {a}, {}, {b}] came
  // back as [{}, {!c}, {a}, {}, {b}] (the same merged problem) at the next two proposals.
  EXPECT_GT(proposals, 1);
}

// Every witness of an explicit path, many of them GLPK's points, is re-checked before use:
// inside the state bounds and with exactly its cell's label (issue 13 item 5). Far from the
// origin and with slanted atoms, so that the LPs' points are not box centres.
TEST(ExplicitFirstPath, WitnessesHaveTheirCellsLabels) {
  for (double o : {0.0, 1e6}) {
    auto num = [](double v) {
      std::ostringstream s;
      s.precision(17);
      s << v;
      return s.str();
    };
    const std::string text =
        "name: slanted\nsystem:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
        "  disturbance: [[0.0001, 0], [0, 0.0001]]\n  noise: [[0.01, 0], [0, 0.01]]\n"
        "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
        "  state_bounds: {lower: [" + num(o) + ", " + num(o) + "], upper: [" + num(o + 10) + ", " +
        num(o + 10) + "]}\n"
        "initial:\n  mean: [" + num(o + 1) + ", " + num(o + 1) + "]\n  covariance: [[0, 0], [0, 0]]\n"
        "predicates:\n"
        "  d1: {h: [1, 1], a: " + num(2 * o + 9.3) + "}\n"
        "  d2: {h: [1, -1], a: 0.7}\n"
        "  d3: {h: [-1, 3], a: " + num(2 * o + 13.1) + "}\n"
        "  goal: {box: {x0: [" + num(o + 7) + ", " + num(o + 8) + "], x1: [" + num(o + 6) + ", " +
        num(o + 9) + "]}}\n"
        "formula: \"F (goal & !d1 & d2) & G (d3 | !d2) & F G goal\"\n";
    Problem p = SpecFromText(text);
    const std::vector<int> subformulas = p.formula.StateSubformulas();
    std::vector<char> bits;
    for (int node : subformulas) bits.push_back(HoldsAtBelief(p, node, p.initial));
    const internal::ExplicitPathSearch search =
        internal::FindExplicitFirstPath(p, subformulas, bits, 16, internal::ExplicitPathLimits());
    ASSERT_TRUE(search.path) << search.outcome;
    const internal::ExplicitPath& path = *search.path;
    ASSERT_EQ(path.witnesses.size(), path.labels.size());
    for (size_t k = 0; k < path.labels.size(); ++k) {
      const Eigen::VectorXd& x = path.witnesses[k];
      for (int i = 0; i < x.size(); ++i) {
        EXPECT_GE(x(i), p.state_bounds.lower(i));
        EXPECT_LE(x(i), p.state_bounds.upper(i));
      }
      for (int node : subformulas) {
        const NodeKind kind = p.formula.node(node).kind;
        if (kind == NodeKind::kTrue || kind == NodeKind::kFalse) continue;
        EXPECT_EQ(HoldsAtMean(p, node, x), Contains(path.labels[k], node))
            << "offset " << o << " cell " << k << " node " << node;
      }
    }
    EXPECT_GT(search.rechecked_points + static_cast<int>(path.labels.size()), 0);
  }
}

TEST(DiscretePlanner, BlockingTheFirstMoveExcludesEveryPath) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [8, 9]}}\n", "F a & F b", 5.0));
  DiscretePlanner planner(p, Bounded(12));
  DiscretePlanner::Result first = planner.Next();
  ASSERT_TRUE(first.has_path());
  ASSERT_GE(first.path->size(), 2);
  ASSERT_TRUE(first.path->required[1].empty());
  // "Reaching cell 1 with no requirement failed": every path has a cell 1.
  planner.Block(Counterexample::Prefix(*first.path, 1));
  DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted) << r.message;
}

TEST(DiscretePlanner, MalformedCounterexamplesAreRejected) {
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "F a", 5.0));
  DiscretePlanner planner(p, Bounded(4));
  DiscretePlanner::Result r = planner.Next();
  ASSERT_TRUE(r.has_path());
  EXPECT_THROW(planner.Block(Counterexample::Prefix(*r.path, r.path->size())),
               std::invalid_argument);
  AbstractPath bad = *r.path;
  bad.labels[0].push_back(p.formula.root());
  EXPECT_THROW(planner.Block(Counterexample::ExactLasso(bad)), std::invalid_argument);
  AbstractPath looped = *r.path;
  looped.loop = 0;
  EXPECT_THROW(planner.Block(Counterexample::ExactLasso(looped)), std::invalid_argument);
}

TEST(MinimizeRequired, DropsWhatTheFormulaDoesNotNeed) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [3, 4]}}\n", "F a", 5.0));
  const int a = Node(p, "a"), b = Node(p, "b");
  (void)b;
  // Sets of state subformulas: only a (and `true` from F) are state subformulas here.
  std::vector<std::vector<int>> start{{}, {a}, {a}};
  auto req = MinimizeRequired(p.formula, start, std::nullopt);
  EXPECT_EQ(req, (std::vector<std::vector<int>>{{}, {}, {a}}));
  EXPECT_THROW(MinimizeRequired(p.formula, {{}, {}}, std::nullopt), std::invalid_argument);
}

TEST(DiscretePlanner, StatisticsCountChecksAndSeconds) {
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "F a", 5.0));
  DiscretePlanner::Options o = Bounded(8, 1, 1.0);
  o.explicit_first_path = false;
  DiscretePlanner planner(p, o);
  DiscretePlanner::Result r = planner.Next();
  ASSERT_TRUE(r.has_path());
  EXPECT_EQ(r.statistics.bound, r.bound);
  EXPECT_GE(r.statistics.checks, 1);
  EXPECT_GE(r.statistics.z3_seconds, 0.0);
  EXPECT_LE(r.statistics.z3_seconds, r.statistics.total_seconds + 1e-9);
  EXPECT_EQ(planner.cumulative_statistics().checks, r.statistics.checks);
}

TEST(DiscretePlanner, TinyTimeBudgetGivesUnknown) {
  Problem p = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  DiscretePlanner::Options o;
  o.time_budget_seconds = 1e-9;
  o.explicit_first_path = false;
  DiscretePlanner planner(p, o);
  DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kUnknown);
  EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
}

// F a1 | ... | F a13 on a line: 13 state subformulas, more than the label search takes; the
// chain search gives up on its first obligation (13 eventualities, none implying another).
std::string ThirteenTargets() {
  std::string predicates, formula;
  for (int i = 1; i <= 13; ++i) {
    const std::string name = "a" + std::to_string(i);
    predicates += "  " + name + ": {box: {x0: [" + std::to_string(0.5 * i) + ", " +
                  std::to_string(0.5 * i + 0.25) + "]}}\n";
    formula += (i > 1 ? " | F " : "F ") + name;
  }
  return Line(predicates, formula, 0.1);
}

TEST(DiscretePlanner, ExplicitFirstPathAnswersWithoutZ3UntilABlock) {
  Problem p = SpecFromText(
      Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [7, 8]}}\n", "F a | F b", 5.0));
  DiscretePlanner::Options z3_only = Bounded(8, 1, 1.0);
  z3_only.explicit_first_path = false;
  DiscretePlanner reference(p, z3_only);
  const DiscretePlanner::Result expected = reference.Next();
  ASSERT_TRUE(expected.has_path());

  DiscretePlanner planner(p, Bounded(8, 1, 1.0));
  const DiscretePlanner::Result first = planner.Next();
  ASSERT_TRUE(first.has_path()) << first.message;
  ExpectValidPath(p, *first.path);
  EXPECT_NE(first.message.find("explicit search"), std::string::npos) << first.message;
  EXPECT_EQ(first.statistics.checks, 0);
  EXPECT_EQ(first.statistics.z3_seconds, 0.0);
  EXPECT_GT(first.statistics.explicit_seconds, 0.0);
  EXPECT_LE(first.statistics.explicit_seconds, first.statistics.total_seconds + 1e-9);
  EXPECT_EQ(first.bound, expected.bound);  // both the smallest bound with a path
  // Asked again without a block: the same answer, still without Z3.
  const DiscretePlanner::Result again = planner.Next();
  ASSERT_TRUE(again.has_path());
  EXPECT_EQ(again.path->labels, first.path->labels);
  EXPECT_EQ(planner.cumulative_statistics().checks, 0);
  // After a block Z3 answers, from the explicit path's bound on, and the block holds.
  planner.Block(Counterexample::ExactLasso(*first.path));
  const DiscretePlanner::Result second = planner.Next();
  ASSERT_TRUE(second.has_path()) << second.message;
  ExpectValidPath(p, *second.path);
  EXPECT_GE(second.statistics.checks, 1);
  EXPECT_EQ(second.message.find("explicit search"), std::string::npos) << second.message;
  EXPECT_TRUE(second.path->labels != first.path->labels || second.path->loop != first.path->loop);
  EXPECT_GE(second.bound, first.bound);
  EXPECT_EQ(planner.cumulative_statistics().checks, second.statistics.checks);
}

TEST(DiscretePlanner, BlocksGivenBeforeTheFirstCallReachZ3) {
  // A block before any Next(): the explicit search is skipped and Z3 applies the block.
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "F a", 5.0));
  DiscretePlanner probe(p, Bounded(8, 1, 1.0));
  const DiscretePlanner::Result first = probe.Next();
  ASSERT_TRUE(first.has_path());
  DiscretePlanner planner(p, Bounded(8, 1, 1.0));
  planner.Block(Counterexample::ExactLasso(*first.path));
  const DiscretePlanner::Result r = planner.Next();
  EXPECT_GE(r.statistics.checks, 1);
  if (r.has_path())
    EXPECT_TRUE(r.path->labels != first.path->labels || r.path->loop != first.path->loop);
}

TEST(DiscretePlanner, ExplicitSearchWithManyLabelsFindsTheShortestLasso) {
  // Seven state subformulas (six walls and home): 128 labels, more than the successor lists
  // are built for, so loops are searched label by label. The shortest lasso: start, home.
  std::string predicates, formula;
  for (int i = 1; i <= 6; ++i) {
    predicates += "  w" + std::to_string(i) + ": {box: {x0: [" + std::to_string(5.0 + 0.5 * i) +
                  ", " + std::to_string(5.2 + 0.5 * i) + "]}}\n";
    formula += "G !w" + std::to_string(i) + " & ";
  }
  predicates += "  home: {box: {x0: [2, 3]}}\n";
  Problem p = SpecFromText(Line(predicates, formula + "F G home", 1.0));
  DiscretePlanner::Options shortest = Bounded(12, 0, 1.0);
  shortest.shortest = true;
  shortest.explicit_first_path = false;
  DiscretePlanner reference(p, shortest);
  const DiscretePlanner::Result expected = reference.Next();
  ASSERT_TRUE(expected.has_path()) << expected.message;

  DiscretePlanner planner(p, Bounded(12, 0, 1.0));
  const DiscretePlanner::Result r = planner.Next();
  ASSERT_TRUE(r.has_path()) << r.message;
  EXPECT_NE(r.message.find("(explicit search, "), std::string::npos) << r.message;
  ExpectValidPath(p, *r.path);
  ASSERT_TRUE(r.path->loop.has_value());
  EXPECT_EQ(r.bound, expected.bound);
  EXPECT_TRUE(Contains(r.path->required.back(), Node(p, "home")));  // with the six !w
}

TEST(DiscretePlanner, ExplicitSearchLeavesLargeProblemsToZ3) {
  Problem p = SpecFromText(ThirteenTargets());
  DiscretePlanner planner(p, Bounded(20, 1, 1.5));
  const DiscretePlanner::Result r = planner.Next();
  ASSERT_TRUE(r.has_path()) << r.message;
  ExpectValidPath(p, *r.path);
  EXPECT_GE(r.statistics.checks, 1);
  EXPECT_NE(r.message.find("explicit search: an obligation of more than 8 terms"), std::string::npos)
      << r.message;
}

TEST(DiscretePlanner, TimeBudgetCountsTheExplicitSearchToo) {
  // The explicit search gives up here, and Z3 then has no time left.
  Problem p = SpecFromText(ThirteenTargets());
  DiscretePlanner::Options o = Bounded(20, 1, 1.5);
  o.time_budget_seconds = 1e-9;
  DiscretePlanner planner(p, o);
  const DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kUnknown);
  EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
}

TEST(QuadrotorPaths, FirstFivePathsSatisfyTheFormula) {
  Problem p = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  DiscretePlanner::Options o;
  o.max_bound = 24;
  PathListing listing = FirstPaths(p, 5, o);
  ASSERT_EQ(listing.paths.size(), 5u) << (listing.end ? listing.end->message : "");
  std::set<std::pair<std::vector<std::vector<int>>, std::optional<int>>> distinct;
  for (const AbstractPath& path : listing.paths) {
    ExpectValidPath(p, path);
    distinct.insert({path.labels, path.loop});
  }
  EXPECT_EQ(distinct.size(), 5u);
  const std::string text = FormatPaths(p, listing);
  EXPECT_EQ(text.rfind("path 1: bound ", 0), 0u) << text;
  EXPECT_NE(text.find("path 5: bound "), std::string::npos) << text;
  EXPECT_NE(text.find("  cell 0: label {"), std::string::npos) << text;
}

TEST(QuadrotorPaths, ShortestOptionFindsThePathAtTheSmallestBound) {
  Problem p = LoadSpec(SourcePath("specs/quadrotor_inspection.yaml"));
  DiscretePlanner::Options every = Bounded(24, 0, 1.0);
  DiscretePlanner stepwise(p, every);
  DiscretePlanner::Result smallest = stepwise.Next();
  ASSERT_TRUE(smallest.has_path()) << smallest.message;

  DiscretePlanner::Options o = Bounded(24, 2, 3.0);
  o.shortest = true;
  DiscretePlanner planner(p, o);
  DiscretePlanner::Result r = planner.Next();
  ASSERT_TRUE(r.has_path()) << r.message;
  ExpectValidPath(p, *r.path);
  EXPECT_EQ(r.bound, smallest.bound);
  EXPECT_EQ(r.path->bound, smallest.bound);
  EXPECT_LE(r.path->size(), smallest.bound + 1);
}

TEST(QuadrotorPaths, ListingEndsWhenTheBoundIsExhausted) {
  Problem p =
      SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n  b: {box: {x0: [6, 10]}}\n", "G a & F b", 1.5));
  PathListing listing = FirstPaths(p, 3, Bounded(5));
  EXPECT_TRUE(listing.paths.empty());
  ASSERT_TRUE(listing.end.has_value());
  EXPECT_EQ(FormatPaths(p, listing), "no further path up to bound 5\n");
}

TEST(ExplicitAbstraction, LineHasTheExpectedCells) {
  Problem p = SpecFromText(Line("  a: {box: {x0: [1, 2]}}\n", "F a", 5.0));
  ExplicitAbstraction abs(p);
  // State subformulas: `true` (from F) and a. Cells: {true}, {true, a}.
  EXPECT_EQ(abs.cells().size(), 2u);
  EXPECT_EQ(abs.initial_label().size(), 1u);
  // From 5 in one step of at most 1, a = (1, 2) is out of reach.
  ASSERT_EQ(abs.initial_successors().size(), 1u);
}

}  // namespace
}  // namespace idprtl
