// Exact timing in the continuous layer (issue 27 item 4): the formula unrolled over a plan's
// positions (src/trajopt/timed_unrolling.h) against the lasso evaluator and a brute force, its
// MILP encoding against brute force, and the whole-horizon MILP (ConvexStage::SolveHorizon)
// against the exact minimum time of a deadline.

#include <gtest/gtest.h>

#include <fstream>
#include <optional>
#include <sstream>
#include <random>
#include <string>
#include <vector>

#include "idprtl/deadline_proof.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/trajopt.h"
#include "idprtl/verify.h"
#include "test_util.h"
#include "timed_random.h"
#include "synthesis/horizon_retimer.h"
#include "trajopt/sparse_milp.h"
#include "trajopt/timed_unrolling.h"

namespace idprtl {
namespace {

using internal::PositionDag;
using testing::Lasso;

bool LeafValue(const Lasso& l, const Literal& lit, int position) {
  return (l.val[position][lit.atom] != 0) != lit.negated;
}

TEST(TimedUnrolling, MatchesTheLassoEvaluatorOnRandomFormulasAndLassos) {
  std::mt19937 rng(2724);
  int timed = 0, held = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    f.set_root(testing::RandomFormula(f, rng, 1 + trial % 4));
    timed += f.IsTimed() ? 1 : 0;
    const Lasso l = testing::RandomLasso(rng);
    const std::optional<PositionDag> dag = internal::UnrollOverPositions(f, l.length, l.loop);
    ASSERT_TRUE(dag.has_value());
    const bool want = testing::Evaluate(f, l).Holds();
    ASSERT_EQ(dag->Holds([&](const Literal& lit, int k) { return LeafValue(l, lit, k); }), want)
        << "trial " << trial << ": " << f.ToString({"a", "b", "c"}) << " on " << l.length << " positions, loop "
        << (l.loop ? std::to_string(*l.loop) : "none");
    held += want ? 1 : 0;
  }
  EXPECT_GT(timed, 2000);
  EXPECT_GT(held, 400);
  EXPECT_LT(held, 3600);
}

TEST(TimedUnrolling, HugeBoundsCostWhatTheLoopCosts) {
  // F[1000000,1000000] a on the lasso 0 1 2 3 2 3 ...: position 2 (even), a DAG of one leaf.
  Formula f;
  const int a = f.Lit({0, false});
  f.set_root(f.Until(f.True(), a, 1000000, 1000000));
  const std::optional<PositionDag> dag = internal::UnrollOverPositions(f, 4, 2);
  ASSERT_TRUE(dag.has_value());
  EXPECT_LT(dag->nodes.size(), 16u);
  EXPECT_TRUE(dag->Holds([](const Literal&, int k) { return k == 2; }));
  EXPECT_FALSE(dag->Holds([](const Literal&, int k) { return k == 3; }));
  // Without a loop the witness is past the end: false, whatever the leaves.
  const std::optional<PositionDag> finite = internal::UnrollOverPositions(f, 4, std::nullopt);
  ASSERT_TRUE(finite.has_value());
  EXPECT_EQ(finite->root, 1);
}

TEST(TimedUnrolling, ABoundedFormulaIsDecidedWithinItsHorizon) {
  // FormulaHorizon: the positions 0..h decide a bounded formula: a plan without loop of h steps
  // has the same verdict as any longer run (lasso or not) with the same first h + 1 positions.
  std::mt19937 rng(1224);
  int bounded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Formula f;
    f.set_root(testing::RandomFormula(f, rng, 1 + trial % 4));
    const std::optional<long long> h = internal::FormulaHorizon(f);
    if (!h || *h > 20) continue;
    ++bounded;
    Lasso l = testing::RandomLasso(rng);
    // The run's first h + 1 positions, as a plan without loop.
    Lasso prefix;
    prefix.length = static_cast<int>(*h) + 1;
    int p = 0;
    for (int t = 0; t < prefix.length; ++t) {
      prefix.val.push_back(l.val[p]);
      if (p + 1 < l.length) ++p;
      else if (l.loop) p = *l.loop;
      else break;  // a shorter run: not comparable
    }
    if (static_cast<int>(prefix.val.size()) < prefix.length) continue;
    ASSERT_EQ(testing::Evaluate(f, prefix).Holds(), testing::Evaluate(f, l).Holds())
        << f.ToString({"a", "b", "c"}) << " horizon " << *h;
  }
  EXPECT_GT(bounded, 300);
}

TEST(TimedUnrolling, TheMilpEncodingIsExactAgainstBruteForce) {
  // Leaves over fixed columns v (0 or 1 by a random valuation; a leaf's row -v <= -0.5 holds
  // iff v = 1): the MILP is feasible iff the formula holds on the lasso.
  std::mt19937 rng(2725);
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Formula f;
    f.set_root(testing::RandomFormula(f, rng, 1 + trial % 4));
    const Lasso l = testing::RandomLasso(rng);
    const std::optional<PositionDag> dag = internal::UnrollOverPositions(f, l.length, l.loop);
    ASSERT_TRUE(dag.has_value());
    internal::SparseLp lp;
    const int vars = l.length * 6;  // (position, atom, negated)
    lp.objective = Eigen::VectorXd::Zero(vars);
    lp.col_lower = Eigen::VectorXd::Zero(vars);
    lp.col_upper = Eigen::VectorXd::Zero(vars);
    for (int k = 0; k < l.length; ++k)
      for (int a = 0; a < 3; ++a)
        for (int neg = 0; neg < 2; ++neg) {
          const double v = LeafValue(l, {a, neg != 0}, k) ? 1.0 : 0.0;
          lp.col_lower(k * 6 + a * 2 + neg) = lp.col_upper(k * 6 + a * 2 + neg) = v;
        }
    std::vector<int> binaries, columns;
    auto row_of = [](const Literal& lit, int k) {
      internal::LiteralRow r;
      r.cols = {k * 6 + lit.atom * 2 + (lit.negated ? 1 : 0)};
      r.vals = {-1.0};
      r.rhs = -0.5;
      return r;
    };
    ASSERT_TRUE(internal::EncodePositionDag(*dag, row_of, &lp, &binaries, &columns));
    const bool want = testing::Evaluate(f, l).Holds();
    const internal::SparseMilpResult r =
        internal::SolveSparseMilp(lp, binaries, internal::SparseMilpSolver::kCbc, 30.0, true, nullptr);
    ASSERT_TRUE(r.status == internal::SparseMilpStatus::kFeasible || r.status == internal::SparseMilpStatus::kInfeasible);
    ASSERT_EQ(r.status == internal::SparseMilpStatus::kFeasible, want)
        << "trial " << trial << ": " << f.ToString({"a", "b", "c"}) << " on " << l.length << " positions, loop "
        << (l.loop ? std::to_string(*l.loop) : "none");
    (want ? feasible : infeasible) += 1;
  }
  EXPECT_GT(feasible, 30);
  EXPECT_GT(infeasible, 30);
}

// A 1-D double integrator (p, v), dt 1, |u| <= 1, starting at rest at 0, nearly no noise:
// the goal p >= 10 is first reachable at step 6 with v free (p(k) <= k^2 / 2, and 6^2 / 2 = 18;
// at 5 steps, 12.5 >= 10 too): the exact minimum time comes from the deadline proof's LPs.
std::string Line(const std::string& formula) {
  return R"(name: line
system:
  states: [p, v]
  inputs: [a]
  A: [[1, 1], [0, 1]]
  B: [[0.5], [1]]
  C: [[1, 0], [0, 1]]
  disturbance: {diagonal: [1e-8, 1e-8]}
  noise: {diagonal: [1e-8, 1e-8]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-50, -20], upper: [50, 20]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1e-8, 1e-8]}
eps: 0.05
predicates:
  goal: {box: {p: [10, 50]}}
  slow: {box: {v: [-1, 1]}}
formula: ")" + formula + "\"\n";
}

TEST(HorizonMilp, DeadlinesAgainstTheExactMinimumTime) {
  // The fewest steps to the goal by the deadline proof's exact reachability: a deadline one
  // shorter is refuted there; the horizon MILP is infeasible at that deadline and finds a
  // verified plan at the minimum, for a bounded formula (no loop) and with a G (hover loop).
  int fewest = -1;
  for (int d = 1; d <= 12 && fewest < 0; ++d) {
    const Problem p = testing::SpecFromText(Line("F[0," + std::to_string(d) + "] goal"));
    if (!ProveMissedDeadline(p).proved) fewest = d;
  }
  ASSERT_EQ(fewest, 5);  // 1/2 k^2 >= 10 first at k = 5 (12.5), by full throttle
  ConvexStage::Options o;
  o.time_budget = 30;
  for (int d : {fewest - 1, fewest}) {
    const Problem p = testing::SpecFromText(Line("F[0," + std::to_string(d) + "] goal"));
    ConvexStage stage(p);
    const ConvexStage::Result r = stage.SolveHorizon(d, std::nullopt, o);
    if (d < fewest) {
      EXPECT_EQ(r.status, ConvexStage::Status::kInfeasible) << r.message;
    } else {
      ASSERT_EQ(r.status, ConvexStage::Status::kFeasible) << r.message;
      EXPECT_TRUE(VerifyPlan(p, *r.plan).valid);
      EXPECT_EQ(r.plan->steps(), d);
    }
  }
  // Reach by the deadline, then stay slow there forever: a loop of one step (hover).
  const Problem p = testing::SpecFromText(Line("F[0,8] (goal & G slow)"));
  ConvexStage stage(p);
  const ConvexStage::Result r = stage.SolveHorizon(9, 8, o);
  ASSERT_EQ(r.status, ConvexStage::Status::kFeasible) << r.message;
  EXPECT_TRUE(VerifyPlan(p, *r.plan).valid);
  EXPECT_EQ(r.plan->loop_start, std::optional<int>(8));
}

TEST(HorizonMilp, ARepairKeepsTheReferencesLiteralsAndProvesNothing) {
  // A reference that drifts too slowly (a = 0.2: p = 0.1 k^2 reaches the goal at step 10)
  // misses F[0,8] goal. The repair keeps every leaf the reference satisfies before position
  // 4 (here: it is below the goal and slow) and retimes the rest.
  const Problem p = testing::SpecFromText(Line("F[0,8] goal & G[0,3] slow"));
  Plan reference;
  reference.inputs.assign(12, Eigen::VectorXd::Constant(1, 0.2));
  ASSERT_FALSE(VerifyPlan(p, reference).valid);
  ConvexStage::Options o;
  o.time_budget = 30;
  o.horizon_reference = &reference;
  o.horizon_keep_until = 4;
  ConvexStage stage(p);
  const ConvexStage::Result r = stage.SolveHorizon(8, std::nullopt, o);
  ASSERT_EQ(r.status, ConvexStage::Status::kFeasible) << r.message;
  EXPECT_TRUE(VerifyPlan(p, *r.plan).valid);
  // Every literal of the formula that holds at the reference's mean at a kept position holds
  // at the repaired plan's (both back-offs are those of constant noise: the same).
  const std::vector<Belief> ref = SimulatePlan(p, reference.inputs), got = SimulatePlan(p, r.plan->inputs);
  int kept = 0;
  for (int k = 0; k < 4; ++k)
    for (const Literal& l : p.formula.LiteralsUnder(p.formula.root())) {
      const Atom& a = p.atoms[l.atom];
      auto value = [&](const Belief& b) { return (l.negated ? -1.0 : 1.0) * (a.a - a.h.dot(b.mean)); };
      if (value(ref[k]) <= 1e-6 * (1 + std::abs(a.a))) continue;
      ++kept;
      EXPECT_GT(value(got[k]), 0.0) << "atom " << l.atom << " at " << k;
    }
  EXPECT_GT(kept, 8);
  // Restricted, an infeasible MILP is no verdict on the shape: F[0,4] goal is out of reach
  // (fewest 5 steps), yet the repair says kFailed.
  const Problem q = testing::SpecFromText(Line("F[0,4] goal"));
  ConvexStage short_stage(q);
  ConvexStage::Options oq = o;
  oq.horizon_keep_until = 2;
  EXPECT_EQ(short_stage.SolveHorizon(4, std::nullopt, oq).status, ConvexStage::Status::kFailed);
  oq.horizon_reference = nullptr;
  EXPECT_EQ(short_stage.SolveHorizon(4, std::nullopt, oq).status, ConvexStage::Status::kInfeasible);
}

// The repository's reach-avoid with a deadline, its bound rewritten.
Problem ReachAvoidWithin(const std::string& formula) {
  std::string text;
  {
    std::ifstream in(testing::SourcePath("specs/examples/reach_avoid_deadline.yaml"));
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const std::size_t at = text.find("formula: ");
  const std::size_t end = text.find('\n', at);
  text.replace(at, end - at, "formula: \"" + formula + "\"");
  return testing::SpecFromText(text);
}

TEST(HorizonMilpSolve, TightDeadlinesThatTheUntimedPlansMissAreSolved) {
  // Before the horizon MILP, U[0,40] and U[0,64] stayed `unknown` at every time limit: the
  // untimed over-approximation's plans take 88-153 steps. Now the whole-horizon MILP of the
  // exact timed formula finds them; with a G (a hover loop) too.
  for (const std::string f : {"!obstacle U[0,40] goal", "!obstacle U[0,64] goal", "F[0,30] (goal & G !obstacle) & G !obstacle"}) {
    const Problem pb = ReachAvoidWithin(f);
    Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
    so.seed = 1;
    so.time_limit = 60;
    Synthesizer synth(pb, so);
    const Synthesizer::Result r = synth.Solve();
    ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << f << ": " << r.message;
    EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid) << f;
    EXPECT_EQ(r.statistics.stage, "horizon_milp") << f;
    EXPECT_GE(r.statistics.horizon_milps, 1) << f;
  }
}

TEST(HorizonRetimer, OneTurnGoesOnToTheNextShapeWhenAShapeIsDecidedAtOnce) {
  // F[0,40] at speed at most 1 to p >= 34: the shapes of 16 and 32 steps are infeasible (in
  // milliseconds), the one of 40 steps has plans. A turn through the shapes (the synthesizer's
  // after a convex stage ran out of time) tries them in order within its budget. Before, a
  // turn tried only the shortest open shape, and a first path whose convex stage took the
  // limit left the horizon MILP one shape (the held-out 40-step door puzzle). One plain turn
  // still tries one shape.
  std::string text = Line("G[0,40] slow & F[0,40] goal");
  text.replace(text.find("goal: {box: {p: [10, 50]}}"), 26, "goal: {box: {p: [34, 50]}}");
  const Problem pb = testing::SpecFromText(text);
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.time_limit = 60;
  const internal::HorizonRetimer::Progress progress;
  for (const bool through_shapes : {false, true}) {
    SCOPED_TRACE(through_shapes ? "through the shapes" : "one shape");
    Synthesizer::Statistics st;
    internal::HorizonRetimer retimer(pb, so, /*timed=*/true, std::chrono::steady_clock::now(), &st, &progress);
    ASSERT_TRUE(retimer.bounded_formula());
    if (!through_shapes) {
      EXPECT_FALSE(retimer.Turn());
      EXPECT_EQ(st.horizon_milps, 1);
      continue;
    }
    ASSERT_TRUE(retimer.Turn(/*through_shapes=*/true)) << retimer.last();
    ASSERT_TRUE(retimer.found().plan.has_value());
    EXPECT_EQ(retimer.found().plan->steps(), 40);
    EXPECT_TRUE(VerifyPlan(pb, *retimer.found().plan).valid);
    EXPECT_EQ(st.horizon_milps, 3);  // 16, 32, 40
  }
}

TEST(HorizonMilpSolve, AMissedDeadlineIsProvedByTheMilpAtEveryLength) {
  // U[0,24]: the detour around the obstacle needs more steps, and the deadline proofs do not
  // cover it (the mean alone reaches the goal at step 19). Under constant noise the MILP at the
  // formula's horizon and at every shorter length, all infeasible with loosened rows, prove it.
  const Problem pb = ReachAvoidWithin("!obstacle U[0,24] goal");
  ASSERT_FALSE(ProveMissedDeadline(pb).proved);
  Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
  so.seed = 1;
  so.time_limit = 60;
  Synthesizer synth(pb, so);
  const Synthesizer::Result r = synth.Solve();
  EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << r.message;
  EXPECT_EQ(r.proof, "horizon-milp");
  EXPECT_NE(r.proof_detail.find("0..24"), std::string::npos) << r.proof_detail;
  EXPECT_GE(r.statistics.horizon_milps, 2);
}

TEST(HorizonMilpSolve, TwoDeadlinesRefutedJointly) {
  // Each deadline alone can be met (the goal by step 5, `back` by step 3), both cannot: no
  // minimum-time proof, but the horizon MILP's. With the deadlines further apart, a plan.
  auto spec = [](const std::string& formula) {
    std::string t = Line(formula);
    t.replace(t.find("  slow:"), 0, "  back: {box: {p: [-50, -3]}}\n");
    return testing::SpecFromText(t);
  };
  for (const std::string f : {"F[0,6] goal & F[0,6] back", "F[0,30] goal & F[0,6] back"}) {
    const Problem pb = spec(f);
    ASSERT_FALSE(ProveMissedDeadline(pb).proved) << f;
    Synthesizer::Options so = Synthesizer::Options::FromProblem(pb);
    so.seed = 1;
    so.time_limit = 60;
    Synthesizer synth(pb, so);
    const Synthesizer::Result r = synth.Solve();
    if (f[4] == '6') {
      EXPECT_EQ(r.status, Synthesizer::Status::kInfeasible) << f << ": " << r.message;
      EXPECT_EQ(r.proof, "horizon-milp") << f;
    } else {
      ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << f << ": " << r.message;
      EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid) << f;
    }
  }
}

TEST(HorizonMilp, MinPositionsIsALowerBoundOnRandomFormulasAndFiniteRuns) {
  std::mt19937 rng(2412);
  int held = 0, tight = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    f.set_root(testing::RandomFormula(f, rng, 1 + trial % 4));
    testing::Lasso l = testing::RandomLasso(rng);
    l.loop.reset();  // a plan without loop: past its end nothing holds
    const long long need = internal::FormulaMinPositions(f);
    if (!testing::Evaluate(f, l).Holds(f.root(), 0)) continue;
    ++held;
    tight += need == l.length ? 1 : 0;
    ASSERT_LE(need, l.length) << f.ToString({"a", "b", "c"}) << " holds on " << l.length << " positions";
  }
  EXPECT_GT(held, 500);
  EXPECT_GT(tight, 50);
}

}  // namespace
}  // namespace idprtl
