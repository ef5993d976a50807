// Refinement driven by search failures (src/synthesis/refinement.h, docs/discrete_layer.md):
// a coarse path that the continuous layer cannot realize is refined where it failed (the
// non-convex subformulas of the cells up to the failure split into convex pieces), the
// refined run is handed to the continuous layer, and the coarse labels stay elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/plan.h"
#include "idprtl/search.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "synthesis/refinement.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SpecFromText;

// A 2-D single integrator, |u_i| <= 1 (max-norm steps of at most 1), deterministic, on a
// detour of stones: s1 (the start pad) up to s2, across s4 and s5 (s3 and s6 are corners the
// shortest run cuts), down to s7, then the goal. The
// stones are apart (no step lands between two of them and on neither), and the straight line
// from the start to the goal, which the convex stage's relaxation (the LP without the
// disjunction) takes, crosses no stone: its disjunct choice (one stone per stretch of
// positions outside every stone) fails on the coarse cell `s1 | ... | s7`. Each stone alone
// is convex, so the refined run's LP is exact.
std::string DetourSpec(const std::string& extra_predicates, const std::string& after_goal) {
  std::ostringstream s;
  s << "name: detour\nsystem:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
    << "  disturbance: {diagonal: [0, 0]}\n  noise: {diagonal: [0.01, 0.01]}\n"
    << "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n  state_bounds: {lower: [0, 0], upper: [8, 4]}\n"
    << "initial:\n  mean: [0.5, 0.5]\n  covariance: {diagonal: [0, 0]}\npredicates:\n"
    << "  s1: {box: {x0: [0, 1], x1: [0, 1]}}\n"
    << "  s2: {box: {x0: [0.2, 0.8], x1: [1.3, 1.9]}}\n"
    << "  s3: {box: {x0: [0.2, 0.8], x1: [2.2, 2.8]}}\n"
    << "  s4: {box: {x0: [1.3, 1.9], x1: [2.2, 2.8]}}\n"
    << "  s5: {box: {x0: [2.4, 3.0], x1: [2.2, 2.8]}}\n"
    << "  s6: {box: {x0: [3.5, 4.1], x1: [2.2, 2.8]}}\n"
    << "  s7: {box: {x0: [3.5, 4.1], x1: [1.3, 1.9]}}\n"
    << "  goal: {box: {x0: [3.3, 4.3], x1: [0, 1]}}\n"
    << extra_predicates << "formula: \"(s1 | s2 | s3 | s4 | s5 | s6 | s7) U (goal" << after_goal << ")\"\n";
  return s.str();
}

// Options under which only the convex stage can succeed: no Sparse-RRT slice first, one
// sample per cell for the Sparse-RRT (it cannot reach the goal), one search per path.
Synthesizer::Options ConvexOnly() {
  Synthesizer::Options o;
  o.rrt_first_samples = 0;
  o.samples = 1;
  o.search_attempts = 1;
  o.refine_after_searches = 1;  // the refinement at the first failure
  o.time_limit = 60;
  return o;
}

int StonesNode(const Problem& pb) {
  // The root is `stones U (goal ...)`: its left operand is the disjunction of the stones.
  return pb.formula.node(pb.formula.root()).left;
}

TEST(SynthesisRefinement, CoarseFailureIsSolvedOnTheRefinedPath) {
  const Problem pb = SpecFromText(DetourSpec("", ""));
  const Synthesizer::Result r = Synthesizer(pb, ConvexOnly()).Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  EXPECT_EQ(r.statistics.refinements, 1);
  EXPECT_EQ(r.statistics.stage, "convex");
  ASSERT_TRUE(r.plan && r.path);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  // The plan file shows the coarse discrete path (nodes of the problem's own formula), and the
  // plan's cells index it.
  for (const auto& cell : r.path->required)
    for (int node : cell) EXPECT_LT(node, pb.formula.size());
  for (int c : r.plan->cells) EXPECT_LT(c, r.path->size());
  EXPECT_EQ(r.plan->cells.back(), r.path->size() - 1);
  const PlanFile f = r.ToPlanFile(pb);
  EXPECT_EQ(f.stats.refinements, 1);
  EXPECT_EQ(ParsePlanFile(PlanFileToJson(f), "p.json").stats.refinements, 1);
  int visits = 0;  // every stone is on the way: the run steps stone by stone
  r.statistics.Visit([&](const char* name, const auto&) { visits += std::string(name) == "refinements"; });
  EXPECT_EQ(visits, 1);
}

// Only what failed is split: the coarse path fails at the goal (cell 1), so the stones are
// split; the later cell's disjunction `far1 | far2` keeps its coarse label (the convex stage's
// disjunct choice handles it), and the refined path still solves the problem.
TEST(SynthesisRefinement, KeepsCoarseLabelsWhereNothingFailed) {
  const Problem pb = SpecFromText(DetourSpec("  far1: {box: {x0: [6, 7], x1: [0, 1]}}\n"
                                             "  far2: {box: {x0: [6, 7], x1: [3, 4]}}\n",
                                             " & F (far1 | far2)"));
  const int stones = StonesNode(pb);
  const PathListing listing = FirstPaths(pb, 1, DiscretePlanner::Options{});
  ASSERT_EQ(listing.paths.size(), 1u);
  const AbstractPath& coarse = listing.paths[0];
  ASSERT_GE(coarse.size(), 3);
  int far = -1;
  for (int node : coarse.required.back())
    if (node != stones && CellNames(pb, {node})[0].find("far1") != std::string::npos) far = node;
  ASSERT_GE(far, 0) << "the last cell requires far1 | far2";

  internal::FailureRefinement refinement(pb);
  internal::FailureRefinement::Settings s;
  s.sparse_rrt = false;  // the convex stage only
  const auto out = refinement.Try(coarse, 1, s);
  ASSERT_EQ(out.kind, internal::FailureRefinement::Outcome::Kind::kSolved) << out.message;
  EXPECT_EQ(out.split, std::vector<int>{stones});
  ASSERT_TRUE(out.refined && out.plan);
  EXPECT_TRUE(VerifyPlan(pb, *out.plan).valid);
  bool far_kept = false;
  for (int k = 1; k < out.refined->size(); ++k) {
    const auto& req = out.refined->required[k];
    EXPECT_FALSE(std::binary_search(req.begin(), req.end(), stones)) << "cell " << k << " still needs the union";
    far_kept |= std::binary_search(req.begin(), req.end(), far);
  }
  EXPECT_TRUE(far_kept) << "far1 | far2 was split although nothing failed there";
  // At least the stones of the shortest detour (s1, s2, s4, s5, s7: the diagonal steps s2 -> s4
  // and s5 -> s7 are within one step), the goal and a far box.
  EXPECT_GE(out.refined->size(), 7);

  // The same split set is never asked twice: the loop terminates.
  EXPECT_EQ(refinement.Try(coarse, 1, s).kind, internal::FailureRefinement::Outcome::Kind::kNotTried);
  // A failure at the last cell splits the far boxes too (a new, larger split set).
  const auto both = refinement.Try(coarse, coarse.size(), s);
  EXPECT_NE(both.kind, internal::FailureRefinement::Outcome::Kind::kNotTried);
  EXPECT_EQ(both.split.size(), 2u);

  // End to end: one refinement (the stones), and the plan.
  const Synthesizer::Result r = Synthesizer(pb, ConvexOnly()).Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  EXPECT_EQ(r.statistics.refinements, 1);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
}

// The stepping stones with the Sparse-RRT alone (`--stage sparse_rrt`): the coarse cell (the
// union of the stones) fails, the refined path has one cell per stone, and the convex steering
// (one LP into the next stone, FeasibilitySearch::Options::convex_steering) crosses the gaps
// that the LQR steering falls into. Without it the refined search reached cell 1 of 17.
TEST(SynthesisRefinement, SparseRrtCrossesTheSteppingStonesOnTheRefinedPath) {
  const Problem pb = LoadSpec(testing::SourcePath("specs/examples/stepping_stones_gaps.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.convex_stage = false;
  o.search_attempts = 1;
  o.refine_after_searches = 1;  // the refinement at the first failure
  o.seed = 1;
  o.time_limit = 60;
  const Synthesizer::Result r = Synthesizer(pb, o).Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  EXPECT_EQ(r.statistics.stage, "sparse_rrt");
  EXPECT_EQ(r.statistics.refinements, 1);
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  EXPECT_EQ(r.path->size(), 17);  // the coarse image of the refined path: one cell per stone
}

// A loop stuck search after search: with the Sparse-RRT alone every cell of the patrol is
// reached but its loop does not close. After three such searches in a row the refinement is
// asked at once (its convex cells close the loop), rather than after all 20 searches of the
// path (before: 20 iterations, 6 s).
TEST(SynthesisRefinement, AStuckLoopIsRefinedAfterThreeSearches) {
  const Problem pb = LoadSpec(testing::SourcePath("tests/data/specs/closed_loop_patrol.yaml"));
  Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
  o.convex_stage = false;
  o.seed = 0;
  o.time_limit = 60;
  // A first round long enough for three searches in a row (with the default of 2 the path goes
  // back as a soft block first, and the patrol is solved on its 5th iteration without a
  // refinement).
  o.search_attempts = 20;
  std::vector<Synthesizer::Iteration> its;
  Synthesizer synthesizer(pb, o);
  synthesizer.set_progress([&](const Synthesizer::Iteration& it) { its.push_back(it); });
  const Synthesizer::Result r = synthesizer.Solve();
  ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
  EXPECT_EQ(r.statistics.refinements, 1);
  ASSERT_EQ(its.size(), 3u);
  for (const Synthesizer::Iteration& it : its) EXPECT_EQ(it.deepest_cell, it.cells - 1) << it.outcome;
  EXPECT_NE(its.back().outcome.find("feasible on the refined path"), std::string::npos) << its.back().outcome;
}

TEST(SynthesisRefinement, ConvexSteeringStepsMustBePositive) {
  FeasibilitySearch::Options o;
  o.convex_steering_steps = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("convex_steering_steps"), std::string::npos) << why;
}

// A refined product without a run is a proof; splitting only what does not matter leaves a run
// (the wall keeps its coarse label, one cell on both sides).
TEST(SynthesisRefinement, SplitOnlyGivesProofOnlyWhereTheWallIsSplit) {
  const Problem pb = SpecFromText(
      "name: wall\nsystem:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
      "  disturbance: {diagonal: [0.0001, 0.0001]}\n  noise: {diagonal: [0.01, 0.01]}\n"
      "  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n  state_bounds: {lower: [0, 0], upper: [10, 4]}\n"
      "initial:\n  mean: [1, 2]\n  covariance: {diagonal: [0.0001, 0.0001]}\npredicates:\n"
      "  wall: {box: {x0: [4, 6]}}\n  g1: {box: {x0: [8, 9], x1: [0, 1]}}\n  g2: {box: {x0: [8, 9], x1: [3, 4]}}\n"
      "formula: \"G !wall & F (g1 | g2)\"\n");
  int not_wall = -1, goals = -1;
  for (int node : pb.formula.StateSubformulas()) {
    const std::string name = CellNames(pb, {node})[0];
    if (name.find("wall") != std::string::npos) not_wall = node;
    if (name.find("g1") != std::string::npos) goals = node;
  }
  ASSERT_GE(not_wall, 0);
  ASSERT_GE(goals, 0);
  EmptinessOptions goals_only;
  goals_only.split_only = {goals};
  Problem copy = pb;
  const RefinedWitness coarse_wall = FindRefinedWitness(pb, &copy.formula, goals_only);
  ASSERT_EQ(coarse_wall.status, EmptinessResult::Status::kNonEmpty) << coarse_wall.message;
  EXPECT_EQ(coarse_wall.pieces, 2);
  EmptinessOptions wall_only;
  wall_only.split_only = {not_wall};
  Problem copy2 = pb;
  const RefinedWitness split = FindRefinedWitness(pb, &copy2.formula, wall_only);
  ASSERT_EQ(split.status, EmptinessResult::Status::kEmpty) << split.message;
  EXPECT_EQ(split.proof, "abstraction-empty");
  EXPECT_NE(split.proof_detail.find("`!wall`"), std::string::npos) << split.proof_detail;
}

}  // namespace
}  // namespace idprtl
