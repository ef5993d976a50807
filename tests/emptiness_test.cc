// Unbounded emptiness of the abstraction (emptiness.h) and the verdicts the synthesizer
// builds on it: proofs (`abstraction-empty`, `covariance-lower-bound`), bounded results as
// `unknown`, the verifier's tolerances inside the abstraction, and the automatic bound.
#include <gtest/gtest.h>

#include <sstream>

#include "idprtl/emptiness.h"
#include "idprtl/ltl.h"
#include "idprtl/plan.h"
#include "idprtl/search.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

using testing::SpecFromText;
using S = EmptinessResult::Status;

// A 2-D single integrator, |u_i| <= 1, workspace [0, w] x [0, h].
std::string Integrator2d(double w, double h, double x0, double y0, const std::string& noise,
                         const std::string& predicates, const std::string& formula,
                         const std::string& cov = "0.0001", const std::string& cov0 = "") {
  std::ostringstream s;
  s.precision(17);
  s << "name: t\nsystem:\n  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
    << "  disturbance: {diagonal: [" << cov << ", " << cov << "]}\n  noise: {diagonal: [" << noise << ", " << noise
    << "]}\n  input_bounds: {lower: [-1, -1], upper: [1, 1]}\n"
    << "  state_bounds: {lower: [0, 0], upper: [" << w << ", " << h << "]}\n"
    << "initial:\n  mean: [" << x0 << ", " << y0 << "]\n  covariance: {diagonal: [" << (cov0.empty() ? cov : cov0) << ", "
    << (cov0.empty() ? cov : cov0) << "]}\n"
    << "predicates:\n" << predicates << "formula: \"" << formula << "\"\n";
  return s.str();
}

// "Visit r boxes": in order (then home) or in any order, as in benchmarks/bmc_benchmark.cc.
std::string VisitSpec(int r, bool in_order, bool home) {
  int cols = 1;
  while (cols * cols < r) ++cols;
  const double size = 3.0 * cols + 2.0;
  std::ostringstream p;
  p << "  home: {box: {x0: [0, 1], x1: [0, 1]}}\n";
  for (int i = 0; i < r; ++i) {
    const double x = 3.0 * (i % cols) + 2.0, y = 3.0 * (i / cols) + 2.0;
    p << "  b" << i + 1 << ": {box: {x0: [" << x << ", " << x + 1 << "], x1: [" << y << ", " << y + 1 << "]}}\n";
  }
  std::string f;
  if (in_order) {
    f = home ? "F G home" : "true";
    for (int i = r; i >= 1; --i) f = "F(b" + std::to_string(i) + (f == "true" ? ")" : " & " + f + ")");
  } else {
    for (int i = 1; i <= r; ++i) f += (i > 1 ? " & F b" : "F b") + std::to_string(i);
    if (home) f += " & F G home";
  }
  return Integrator2d(size, size, 0.5, 0.5, "0.01", p.str(), f);
}

bool WitnessSatisfies(const Problem& pb, const AbstractPath& w) {
  return HoldsOnLasso(pb.formula, w.size(), w.loop, LeafLevel::kStateSubformulas, [&](int node, int k) {
    return std::binary_search(w.labels[k].begin(), w.labels[k].end(), node);
  });
}

// A wall that no step can cross: {!wall} is one coarse cell on both sides of it; split into
// its half-spaces the two sides are apart, and `G !wall & F goal` has no run at all.
TEST(Emptiness, SeparatingWallIsProvedAfterRefinement) {
  const Problem pb = SpecFromText(Integrator2d(10, 4, 1, 2, "0.01",
                                               "  wall: {box: {x0: [4, 6]}}\n  goal: {box: {x0: [8, 9], x1: [1, 3]}}\n",
                                               "G !wall & F goal"));
  EmptinessOptions coarse;
  coarse.refine = false;
  EXPECT_EQ(CheckEmptiness(pb, coarse).status, S::kNonEmpty);
  const EmptinessResult r = CheckEmptiness(pb);
  ASSERT_EQ(r.status, S::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "abstraction-empty");
  EXPECT_NE(r.proof_detail.find("`!wall`"), std::string::npos) << r.proof_detail;

  Synthesizer::Result s = Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve();
  EXPECT_EQ(s.status, Synthesizer::Status::kInfeasible) << s.message;
  EXPECT_EQ(s.proof, "abstraction-empty");
  const PlanFile f = s.ToPlanFile(pb);
  EXPECT_EQ(f.proof, "abstraction-empty");
  const PlanFile back = ParsePlanFile(PlanFileToJson(f), "p.json");
  EXPECT_EQ(back.proof, "abstraction-empty");
  EXPECT_EQ(back.proof_detail, s.proof_detail);
}

// Refinement for the search (FindRefinedWitness): a union of separate stones is one coarse
// cell; the refined run steps stone by stone, each piece an And node of the formula's copy.
TEST(Emptiness, RefinedWitnessStepsStoneByStone) {
  std::ostringstream p;
  std::string stones;
  for (int i = 0; i < 5; ++i) {
    const double x = 0.2 + 0.9 * i, y = i % 2 ? 1.6 : 1.4;  // no step (|u| <= 1) skips one
    p << "  s" << i + 1 << ": {box: {x0: [" << x << ", " << x + 0.6 << "], x1: [" << y << ", " << y + 0.6 << "]}}\n";
    stones += (i ? " | s" : "s") + std::to_string(i + 1);
  }
  p << "  goal: {box: {x0: [4.7, 5.5], x1: [1.2, 2.4]}}\n";
  const Problem pb = SpecFromText(Integrator2d(9, 4, 0.5, 1.7, "0.01", p.str(), "(" + stones + ") U goal", "0", "0"));
  Problem copy = pb;
  const RefinedWitness rw = FindRefinedWitness(pb, &copy.formula);
  ASSERT_EQ(rw.status, S::kNonEmpty) << rw.message;
  ASSERT_TRUE(rw.refined && rw.coarse);
  EXPECT_EQ(rw.pieces, 5);
  EXPECT_EQ(copy.formula.root(), pb.formula.root());
  // The coarse lasso is a run of the abstraction that satisfies the formula.
  EXPECT_TRUE(WitnessSatisfies(pb, *rw.coarse));
  const AbstractPath& r = *rw.refined;
  ASSERT_EQ(r.size(), rw.coarse->size());
  // Every cell after the start requires one stone (a conjunction of its literals) or the goal,
  // never the disjunction; the stones come in order (the start, cell 0, is on s1).
  const int disjunction = pb.formula.node(pb.formula.root()).left;
  int last_stone = 1;
  for (int k = 1; k < r.size(); ++k) {
    EXPECT_FALSE(std::binary_search(r.required[k].begin(), r.required[k].end(), disjunction)) << k;
    for (int node : r.required[k]) {
      std::vector<std::vector<Literal>> dnf;
      ASSERT_TRUE(copy.formula.Dnf(node, 64, &dnf));
      EXPECT_EQ(dnf.size(), 1u) << "a required set holds a non-convex node at cell " << k;
    }
    const std::vector<std::string> names = CellNames(copy, r.required[k]);
    ASSERT_FALSE(names.empty());
    if (names[0][0] == 's') {
      const int stone = std::stoi(names[0].substr(1));
      EXPECT_EQ(stone, last_stone + 1) << names[0];
      last_stone = stone;
    }
  }
  EXPECT_EQ(last_stone, 5);
  // The search follows the pieces; the plan is valid for the original problem.
  FeasibilitySearch search(copy);
  const FeasibilitySearch::Result found = search.Search(r, {});
  ASSERT_TRUE(found.success()) << found.message;
  EXPECT_TRUE(VerifyPlan(pb, *found.plan).valid);
}

// A wall thinner than one step is jumped: the abstraction must keep that run.
TEST(Emptiness, ThinWallLeavesARun) {
  const Problem pb = SpecFromText(Integrator2d(10, 4, 1, 2, "0.01",
                                               "  wall: {box: {x0: [4, 4.5]}}\n  goal: {box: {x0: [8, 9], x1: [1, 3]}}\n",
                                               "G !wall & F goal"));
  const EmptinessResult r = CheckEmptiness(pb);
  ASSERT_EQ(r.status, S::kNonEmpty) << r.message;
  ASSERT_TRUE(r.witness);
  EXPECT_TRUE(WitnessSatisfies(pb, *r.witness));
}

// A target narrower than any sensing allows (constant noise: every plan has the same
// covariances): proved by the covariance lower bound, naming the atoms and the sds.
TEST(Emptiness, TightTargetIsProvedByTheCovarianceLowerBound) {
  // Measurement variance 0.25, disturbance 1e-4, initial variance 1: the variance falls to
  // about sqrt(1e-4 * 0.25) = 0.005 (sd 0.07), q = 1.645: a box narrower than 2 * 1.645 *
  // 0.07 = 0.23 cannot hold at 95%.
  const Problem pb = SpecFromText(Integrator2d(5, 5, 1, 1, "0.25", "  target: {box: {x0: [3, 3.2], x1: [3, 3.2]}}\n",
                                               "F target", "0.0001", "1"));
  const EmptinessResult r = CheckEmptiness(pb);
  ASSERT_EQ(r.status, S::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
  EXPECT_NE(r.proof_detail.find("`target` holds at no belief after step 0"), std::string::npos) << r.proof_detail;
  EXPECT_NE(r.proof_detail.find("best sd"), std::string::npos);
  EmptinessOptions plain;
  plain.covariance_tightening = false;
  EXPECT_EQ(CheckEmptiness(pb, plain).status, S::kNonEmpty);

  Synthesizer::Result s = Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve();
  EXPECT_EQ(s.status, Synthesizer::Status::kInfeasible) << s.message;
  EXPECT_EQ(s.proof, "covariance-lower-bound");

  // Wide enough: no proof, and a plan.
  const Problem wide = SpecFromText(Integrator2d(5, 5, 1, 1, "0.25", "  target: {box: {x0: [3, 3.6], x1: [3, 3.6]}}\n",
                                                 "F target", "0.0001", "1"));
  EXPECT_EQ(CheckEmptiness(wide).status, S::kNonEmpty);
  EXPECT_EQ(Synthesizer(wide, Synthesizer::Options::FromProblem(wide)).Solve().status, Synthesizer::Status::kFeasible);
}

// The covariance bound is exact for constant noise: the bound is the smallest sd over k >= 1.
TEST(Emptiness, CovarianceLowerBoundMatchesThePlansCovariances) {
  const Problem pb = SpecFromText(Integrator2d(5, 5, 1, 1, "0.01", "  target: {box: {x0: [3, 4]}}\n", "F target"));
  std::string how;
  const std::vector<double> sd = CovarianceLowerBoundSd(pb, &how);
  EXPECT_NE(how.find("constant noise"), std::string::npos);
  const std::vector<Belief> b = SimulatePlan(pb, std::vector<Eigen::VectorXd>(50, Eigen::Vector2d(0.01, 0)));
  double best = 1e300;
  for (int k = 1; k <= 50; ++k) best = std::min(best, std::sqrt(b[k].covariance(0, 0)));
  for (size_t i = 0; i < pb.atoms.size(); ++i) {
    EXPECT_GT(sd[i], 0.0);
    EXPECT_LE(sd[i], best);
    EXPECT_GT(sd[i], best * (1 - 2e-6));  // the safety factor is 1 - 1e-6
  }
}

// Starting very certain (initial variance 1e-8), the position sd grows from 0.031 (step 1) to
// 0.0975 (steady state, measurement variance 0.1, disturbance 0.001). A 0.18-wide target
// needs sd < 0.0547: only steps 1..3 are certain enough. The minimum over all steps (0.031)
// proves nothing; the bound indexed by the step does, where the target is more than 3 steps
// away, and where it is 1.5 away the problem is solved.
std::string CertainStartSpec(double target_x) {
  std::ostringstream p;
  p.precision(17);
  p << "  target: {box: {x0: [" << target_x - 0.09 << ", " << target_x + 0.09 << "], x1: [1.91, 2.09]}}\n";
  return Integrator2d(12, 4, 1, 2, "0.1", p.str(), "F target", "0.001", "1.0e-8");
}

TEST(Emptiness, CertainStartFarTightTargetIsProvedByTheBoundIndexedByStep) {
  const Problem pb = SpecFromText(CertainStartSpec(8));
  EmptinessOptions unindexed;
  unindexed.index_by_step = false;
  EXPECT_EQ(CheckEmptiness(pb, unindexed).status, S::kNonEmpty);
  const EmptinessResult r = CheckEmptiness(pb);
  ASSERT_EQ(r.status, S::kEmpty) << r.message;
  EXPECT_EQ(r.proof, "covariance-lower-bound");
  EXPECT_NE(r.proof_detail.find("tightened by the covariance lower bound of step k"), std::string::npos)
      << r.proof_detail;
  EXPECT_NE(r.proof_detail.find("`target` holds at no belief from step 4 on (target.x0.lo: best sd from step 4 on 0.06"),
            std::string::npos) << r.proof_detail;
  EXPECT_NE(r.proof_detail.find("needs sd < 0.054"), std::string::npos) << r.proof_detail;

  const Synthesizer::Result s = Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve();
  EXPECT_EQ(s.status, Synthesizer::Status::kInfeasible) << s.message;
  EXPECT_EQ(s.proof, "covariance-lower-bound");
}

TEST(Emptiness, CertainStartNearTightTargetIsSolved) {
  const Problem pb = SpecFromText(CertainStartSpec(2.5));
  EXPECT_EQ(CheckEmptiness(pb).status, S::kNonEmpty);
  const Synthesizer::Result s = Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve();
  ASSERT_EQ(s.status, Synthesizer::Status::kFeasible) << s.message;
  ASSERT_TRUE(s.plan);
  EXPECT_TRUE(VerifyPlan(pb, *s.plan).valid);
}

// A plan crossing a wall with its input at the bound plus the verifier's tolerance: valid,
// so the abstraction must keep its run (it does with the tolerances, not without).
TEST(Emptiness, VerifierToleranceOnInputsIsInsideTheAbstraction) {
  const Problem pb = SpecFromText(Integrator2d(10, 4, 4 - 1e-10, 2, "0.01",
                                               "  wall: {box: {x0: [4, 5]}}\n  goal: {box: {x0: [5, 6]}}\n",
                                               "G !wall & F goal", "0"));
  Plan plan;
  plan.inputs = {Eigen::Vector2d(1 + 1.5e-9, 0), Eigen::Vector2d(0, 0)};
  plan.loop_start = 1;  // stay beyond the wall (G !wall needs an infinite run)
  const VerifyResult v = VerifyPlan(pb, plan);
  ASSERT_TRUE(v.valid) << v.message;
  EmptinessOptions exact;
  exact.verifier_tolerances = false;
  EXPECT_EQ(CheckEmptiness(pb, exact).status, S::kEmpty);
  EXPECT_EQ(CheckEmptiness(pb).status, S::kNonEmpty);
  EXPECT_NE(Synthesizer(pb, Synthesizer::Options::FromProblem(pb)).Solve().status, Synthesizer::Status::kInfeasible);
}

// A loop that closes within the verifier's 1e-6 relative tolerance at large coordinates: the
// inputs only move forward, yet `G F a & G F b` holds on the valid plan.
TEST(Emptiness, VerifierToleranceOnLoopClosureIsInsideTheAbstraction) {
  const std::string spec =
      "name: t\nsystem:\n  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n  disturbance: [[0]]\n  noise: [[0.01]]\n"
      "  input_bounds: {lower: [0], upper: [0.1]}\n  state_bounds: {lower: [0], upper: [2000000]}\n"
      "initial:\n  mean: [999999.95]\n  covariance: [[0]]\n"
      "predicates:\n  a: {box: {x0: [-1, 1000000]}}\n  b: {box: {x0: [1000000.5, 3000000]}}\n"
      "formula: \"G F a & G F b\"\n";
  const Problem pb = SpecFromText(spec);
  Plan plan;
  plan.inputs.assign(7, Eigen::VectorXd::Constant(1, 0.1));  // 999999.95 -> 1000000.65
  plan.loop_start = 0;
  const VerifyResult v = VerifyPlan(pb, plan);
  ASSERT_TRUE(v.valid) << v.message;
  EmptinessOptions exact;
  exact.verifier_tolerances = false;
  // (The boxes reach past the workspace, so that the cell outside both is one interval.)
  EXPECT_EQ(CheckEmptiness(pb, exact).status, S::kEmpty);
  EXPECT_EQ(CheckEmptiness(pb).status, S::kNonEmpty);
}

// Nine boxes in order, then home: 21 positions needed. A bound of 20 is a bounded result
// (`unknown`, never `infeasible`); the automatic bound looks as deep as the abstraction needs.
TEST(Emptiness, NineBoxesInOrderNeedMoreThanTwentyAndAreNotInfeasible) {
  const Problem pb = SpecFromText(VisitSpec(9, true, true));
  const EmptinessResult e = CheckEmptiness(pb);
  ASSERT_EQ(e.status, S::kNonEmpty) << e.message;
  ASSERT_TRUE(e.witness);
  EXPECT_TRUE(WitnessSatisfies(pb, *e.witness));
  EXPECT_EQ(e.witness->bound, 21);

  Synthesizer::Options bounded = Synthesizer::Options::FromProblem(pb);
  bounded.max_bound = 20;
  const Synthesizer::Result b = Synthesizer(pb, bounded).Solve();
  EXPECT_EQ(b.status, Synthesizer::Status::kUnknown);
  EXPECT_NE(b.message.find("no abstract path up to bound 20"), std::string::npos) << b.message;
  EXPECT_NE(b.message.find("at bound 21"), std::string::npos) << b.message;
  EXPECT_TRUE(b.proof.empty());

  Synthesizer::Options automatic = Synthesizer::Options::FromProblem(pb);
  automatic.time_limit = 30;
  const Synthesizer::Result a = Synthesizer(pb, automatic).Solve();
  EXPECT_EQ(a.status, Synthesizer::Status::kFeasible) << a.message;
  if (a.plan) EXPECT_TRUE(VerifyPlan(pb, *a.plan).valid);
}

// Refutations that count: the product decides them (its witness has the smallest bound the
// automaton sees), so a bound just too small is answered `unknown` quickly.
TEST(Emptiness, VisitBoxesAnyOrderHasAWitness) {
  for (int r : {6, 8}) {
    const Problem pb = SpecFromText(VisitSpec(r, false, true));
    const EmptinessResult e = CheckEmptiness(pb);
    ASSERT_EQ(e.status, S::kNonEmpty) << r << ": " << e.message;
    EXPECT_TRUE(WitnessSatisfies(pb, *e.witness)) << r;
  }
}

TEST(Emptiness, CountedLimitGivesUpInsteadOfAVerdict) {
  const Problem pb = SpecFromText(VisitSpec(6, false, true));
  EmptinessOptions tiny;
  tiny.max_product_nodes = 10;
  const EmptinessResult r = CheckEmptiness(pb, tiny);
  EXPECT_EQ(r.status, S::kTooLarge);
  EXPECT_NE(r.message.find("product nodes"), std::string::npos) << r.message;
  EmptinessOptions no_cpu;
  no_cpu.cpu_budget_seconds = 1e-9;
  const EmptinessResult c = CheckEmptiness(pb, no_cpu);
  EXPECT_EQ(c.status, S::kTooLarge);
  EXPECT_NE(c.message.find("CPU time budget"), std::string::npos) << c.message;
}

// Refutations that count: visit r boxes in any order or in order (no `F G home`) need bound
// 2r. The shortest-run search says so exactly (capped one below: nothing up to 2r - 1), and a
// solve with --max-bound 2r - 1 is `unknown` ("no abstract path up to bound 2r - 1") without
// a proof, with the bound the abstraction needs in the reason.
TEST(ShortestRun, VisitFamiliesNeedBoundTwoR) {
  for (int r : {6, 8})
    for (bool in_order : {false, true}) {
      SCOPED_TRACE(std::to_string(r) + (in_order ? " in order" : " any order"));
      const Problem pb = SpecFromText(VisitSpec(r, in_order, false));
      const ShortestRunResult full = ShortestRunBound(pb);
      ASSERT_EQ(full.status, ShortestRunResult::Status::kDone) << full.message;
      EXPECT_EQ(full.at_least, 2 * r) << full.message;
      EXPECT_TRUE(full.attained);
      ShortestRunOptions capped;
      capped.max_bound = 2 * r - 1;
      const ShortestRunResult c = ShortestRunBound(pb, capped);
      EXPECT_EQ(c.at_least, 2 * r) << c.message;
      capped.max_bound = 2 * r;
      EXPECT_EQ(ShortestRunBound(pb, capped).at_least, 2 * r);

      Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
      o.max_bound = 2 * r - 1;
      const Synthesizer::Result b = Synthesizer(pb, o).Solve();
      EXPECT_EQ(b.status, Synthesizer::Status::kUnknown) << b.message;
      EXPECT_TRUE(b.proof.empty());
      EXPECT_NE(b.message.find("no abstract path up to bound " + std::to_string(2 * r - 1)), std::string::npos)
          << b.message;
      EXPECT_NE(b.message.find("at bound " + std::to_string(2 * r)), std::string::npos) << b.message;
    }
}

// With F G home the shortest run is a lasso: 2r + 3 for r boxes in order (a one-cell loop).
TEST(ShortestRun, InOrderThenHomeIsALasso) {
  const Problem pb = SpecFromText(VisitSpec(4, true, true));
  const ShortestRunResult s = ShortestRunBound(pb);
  ASSERT_EQ(s.status, ShortestRunResult::Status::kDone) << s.message;
  EXPECT_EQ(s.at_least, 11) << s.message;
  EXPECT_TRUE(s.attained);
  EXPECT_TRUE(s.lasso);
  ShortestRunOptions tiny;
  tiny.max_product_nodes = 5;
  EXPECT_EQ(ShortestRunBound(pb, tiny).status, ShortestRunResult::Status::kTooLarge);
  ShortestRunOptions no_cpu;
  no_cpu.cpu_budget_seconds = 1e-9;
  const ShortestRunResult c = ShortestRunBound(pb, no_cpu);
  EXPECT_EQ(c.status, ShortestRunResult::Status::kTooLarge);
  EXPECT_NE(c.message.find("CPU time budget"), std::string::npos) << c.message;
}

// The example specs of these verdicts (scripts/make_proof_examples.py).
// The tag depends on time: with its share of the time limit spent (a loaded machine), the
// tightened product's emptiness stays the proof (covariance-lower-bound) without the check
// that the plain one is empty too; so these solves get a long limit (a 6 s share).
TEST(Emptiness, ExampleSpecsHaveTheirVerdicts) {
  auto options = [](const Problem& pb) {
    Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
    o.time_limit = 60;
    return o;
  };
  const Problem wall = LoadSpec(testing::SourcePath("specs/examples/separating_wall.yaml"));
  Synthesizer::Result w = Synthesizer(wall, options(wall)).Solve();
  EXPECT_EQ(w.status, Synthesizer::Status::kInfeasible) << w.message;
  EXPECT_EQ(w.proof, "abstraction-empty");

  const Problem noisy = LoadSpec(testing::SourcePath("specs/examples/stepping_stones_gaps_noise.yaml"));
  Synthesizer::Result n = Synthesizer(noisy, options(noisy)).Solve();
  EXPECT_EQ(n.status, Synthesizer::Status::kInfeasible) << n.message;
  EXPECT_EQ(n.proof, "covariance-lower-bound");
  EXPECT_NE(n.proof_detail.find("`stone2` holds at no belief after step 0 (stone2.px.lo: best sd 0.14"),
            std::string::npos) << n.proof_detail;

  // Deterministic: the abstraction has runs, so no proof (and no false one).
  const Problem det = LoadSpec(testing::SourcePath("specs/examples/stepping_stones_gaps.yaml"));
  EXPECT_EQ(CheckEmptiness(det).status, S::kNonEmpty);
}

}  // namespace
}  // namespace idprtl
