// Tests of the convex stage's MILP path for disjunctive cells (issue 23; trajopt.h,
// src/trajopt/milp_stage.cc, disjunction_milp.h, sparse_milp.h).

#include <gtest/gtest.h>

#include <atomic>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "idprtl/plan.h"
#include "idprtl/trajopt.h"
#include "idprtl/verify.h"
#include "test_util.h"
#include "trajopt/sparse_lp.h"
#include "trajopt/sparse_milp.h"

namespace idprtl {
namespace {

using testing::SpecFromText;
using D = ConvexStage::Disjunctions;

// k 1-D or 2-D single integrators (p += u, |u| <= 1), positions in [0, hi], nearly no noise.
// dims = 2: states px1, py1, px2, py2, ...; dims = 1: p1, p2, ...
std::string Robots(int k, int dims, const std::vector<double>& start, double hi, const std::string& preds,
                   const std::string& formula, double umax = 1) {
  const int n = k * dims;
  auto vec = [&](double v) {
    std::ostringstream s;
    for (int i = 0; i < n; ++i) s << (i ? ", " : "") << v;
    return s.str();
  };
  auto eye = [&] {
    std::ostringstream s;
    s << "[";
    for (int i = 0; i < n; ++i) {
      s << (i ? ", " : "") << "[";
      for (int j = 0; j < n; ++j) s << (j ? ", " : "") << (i == j ? 1 : 0);
      s << "]";
    }
    return s.str() + "]";
  };
  std::ostringstream names, inputs, mean;
  for (int r = 1; r <= k; ++r)
    for (int d = 0; d < dims; ++d) {
      const std::string axis = dims == 1 ? "p" : (d == 0 ? "px" : "py");
      names << (names.tellp() > 0 ? ", " : "") << axis << r;
      inputs << (inputs.tellp() > 0 ? ", " : "") << "u" << axis << r;
    }
  for (std::size_t i = 0; i < start.size(); ++i) mean << (i ? ", " : "") << start[i];
  return "name: robots\nsystem:\n  states: [" + names.str() + "]\n  inputs: [" + inputs.str() + "]\n  A: " + eye() +
         "\n  B: " + eye() + "\n  C: " + eye() + "\n  disturbance: {diagonal: [" + vec(1e-12) +
         "]}\n  noise: {diagonal: [" + vec(1e-10) + "]}\n  input_bounds: {lower: [" + vec(-umax) + "], upper: [" +
         vec(umax) + "]}\n  state_bounds: {lower: [" + vec(0) + "], upper: [" + vec(hi) + "]}\ninitial:\n  mean: [" +
         mean.str() + "]\n  covariance: {diagonal: [" + vec(1e-14) + "]}\npredicates:\n" + preds + "formula: \"" +
         formula + "\"\n";
}

// Separation predicates of every pair (1 apart in each sign of each axis) and the pairs' OR
// nodes are built by the test; the spec's formula names every predicate.
struct Team {
  Problem pb;
  int separation = -1;  // AND over pairs of (OR over the pair's half-spaces)
  int goal = -1;        // AND of the goals
};

// Every pair of k 2-D robots at least 1 apart in the max norm: the AND over pairs of the OR of
// the pair's 4 half-spaces, as predicates s<i><j><axis><sign>; *pair_text gets the pairs' ORs.
std::string SeparationPredicates(int k, std::vector<std::string>* pair_text) {
  std::ostringstream preds;
  for (int i = 1; i <= k; ++i)
    for (int j = i + 1; j <= k; ++j) {
      std::vector<std::string> names;
      for (int axis = 0; axis < 2; ++axis)
        for (int sgn : {1, -1}) {
          std::vector<int> h(2 * k, 0);
          h[2 * (i - 1) + axis] = -sgn;
          h[2 * (j - 1) + axis] = sgn;
          const std::string name = "s" + std::to_string(i) + std::to_string(j) + (axis ? "y" : "x") + (sgn > 0 ? "p" : "m");
          preds << "  " << name << ": {h: [";
          for (int c = 0; c < 2 * k; ++c) preds << (c ? ", " : "") << h[c];
          preds << "], a: -1}\n";
          names.push_back(name);
        }
      pair_text->push_back("(" + names[0] + " | " + names[1] + " | " + names[2] + " | " + names[3] + ")");
    }
  return preds.str();
}

Team SwapTeam() {
  // Four 2-D robots: 1 and 2 swap along y = 5, 3 and 4 along y = 1, at least 1 apart in the
  // max norm: every swap must leave the line (the straight LP paths collide). 6 pairs of 4
  // half-spaces: a DNF of 4^6 = 4096 disjuncts, beyond max_disjuncts (64).
  const int k = 4;
  std::ostringstream preds;
  std::vector<std::string> pair_text, goals;
  preds << SeparationPredicates(k, &pair_text);
  const double gx[] = {7, 1, 7, 1}, gy[] = {5, 5, 1, 1};
  for (int i = 1; i <= k; ++i) {
    preds << "  g" << i << ": {box: {px" << i << ": [" << gx[i - 1] - 0.5 << ", " << gx[i - 1] + 0.5 << "], py" << i
          << ": [" << gy[i - 1] - 0.5 << ", " << gy[i - 1] + 0.5 << "]}}\n";
    goals.push_back("g" + std::to_string(i));
  }
  std::string sep = pair_text[0], goal = goals[0];
  for (std::size_t p = 1; p < pair_text.size(); ++p) sep += " & " + pair_text[p];
  for (std::size_t g = 1; g < goals.size(); ++g) goal += " & " + goals[g];
  Team t;
  t.pb = SpecFromText(Robots(k, 2, {1, 5, 7, 5, 1, 1, 7, 1}, 10, preds.str(), "G (" + sep + ") & F (" + goal + ")"));
  // The propositional subformulas of G (sep) and F (goal): the two largest state subformulas.
  for (int node : t.pb.formula.StateSubformulas()) {
    const std::size_t lits = t.pb.formula.LiteralsUnder(node).size();
    if (lits == 24) t.separation = node;
    if (lits == 16) t.goal = node;
  }
  return t;
}

AbstractPath Path(std::vector<std::vector<int>> required, std::optional<int> loop = std::nullopt) {
  AbstractPath p;
  p.labels = required;
  p.required = std::move(required);
  p.loop = loop;
  return p;
}

TEST(ConvexMilp, CellWithMoreThan64DisjunctsSolvesAsAMilp) {
  const Team t = SwapTeam();
  ASSERT_GE(t.separation, 0);
  ASSERT_GE(t.goal, 0);
  std::vector<std::vector<Literal>> dnf;
  ASSERT_FALSE(t.pb.formula.Dnf(t.separation, 64, &dnf));  // more than 64 disjuncts
  const AbstractPath path = Path({{t.separation}, {t.separation, t.goal}}, 1);  // (G: a lasso, hovering at the goals)
  ConvexStage stage(t.pb);
  ConvexStage::Options dnf_only;
  dnf_only.disjunctions = D::kDnf;
  const ConvexStage::Result before = stage.Solve(path, dnf_only);
  EXPECT_EQ(before.status, ConvexStage::Status::kFailed);
  EXPECT_NE(before.message.find("more than 64 disjuncts"), std::string::npos) << before.message;
  // kAuto (the pairs as items of their own, the MILP where their disjunct choice fails) with
  // either MIP solver, and kMilp (the whole tree as a MILP) with CBC (GLPK's first points make
  // it take tens of seconds here: docs/feasibility_search.md).
  const std::pair<D, ConvexStage::MilpSolver> runs[] = {{D::kAuto, ConvexStage::MilpSolver::kGlpk},
                                                        {D::kAuto, ConvexStage::MilpSolver::kCbc},
                                                        {D::kMilp, ConvexStage::MilpSolver::kCbc}};
  for (const auto& [mode, solver] : runs) {
    ConvexStage::Options o;
    o.disjunctions = mode;
    o.milp_solver = solver;
    o.time_budget = 30;  // (a loaded machine; the run takes well under a second)
    const ConvexStage::Result r = stage.Solve(path, o);
    ASSERT_EQ(r.status, ConvexStage::Status::kFeasible)
        << "mode " << static_cast<int>(mode) << " solver " << static_cast<int>(solver) << ": " << r.message << " ("
        << r.lp_solves << " LPs, " << r.milp_solves << " MIPs, " << r.seconds << " s)";
    if (mode == D::kMilp) EXPECT_GT(r.milp_solves, 0);
    ASSERT_TRUE(r.plan.has_value());
    EXPECT_TRUE(VerifyPlan(t.pb, *r.plan).valid);
    // Every pair at least 1 apart at every position (the means; the noise is negligible).
    for (const Belief& b : r.plan->beliefs)
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
          EXPECT_GE(std::max(std::abs(b.mean(2 * i) - b.mean(2 * j)), std::abs(b.mean(2 * i + 1) - b.mean(2 * j + 1))),
                    1.0 - 1e-6);
  }
}

TEST(ConvexMilp, StretchesNoSingleDisjunctFitsAreSplitInLargeTeams) {
  // Five robots (|u| <= 0.5) on [0, 7]^2 that all cross the square to their goals, at least 1
  // apart: 10 pairs, a DNF of 4^10 terms, so kAuto makes each pair an item of the LP disjunct
  // choice. With the MILP out of reach (max_binaries 0), the choice alone must find the
  // crossing. One disjunct per violated stretch, with the earlier choices dropped once, finds
  // none at 8 steps and settles for 16; stretches split until a disjunct fits, and the choices
  // just before a blocked position dropped, reach the goals in 8 (found by a random search
  // over such crossings: 1 of 120).
  const int k = 5;
  std::vector<std::string> pair_text;
  std::ostringstream preds;
  preds << SeparationPredicates(k, &pair_text);
  const double goal[] = {1.48442, 5.82177, 5.93048, 2.38809, 4.23853, 4.80434, 3.42213, 1.91035, 2.52036, 4.18541};
  std::string sep = pair_text[0], goals;
  for (std::size_t p = 1; p < pair_text.size(); ++p) sep += " & " + pair_text[p];
  for (int i = 1; i <= k; ++i) {
    const double gx = goal[2 * (i - 1)], gy = goal[2 * i - 1];
    preds << "  g" << i << ": {box: {px" << i << ": [" << gx - 0.3 << ", " << gx + 0.3 << "], py" << i << ": ["
          << gy - 0.3 << ", " << gy + 0.3 << "]}}\n";
    goals += (i > 1 ? " & g" : "g") + std::to_string(i);
  }
  const Problem pb = SpecFromText(Robots(k, 2, {5.36528, 2.28675, 1.86518, 5.0319, 3.04766, 2.72, 1.48938, 2.25154,
                                                3.47233, 5.79261},
                                         7, preds.str(), "G (" + sep + ") & F (" + goals + ")", 0.5));
  std::vector<int> nodes;  // the separation's and the goals' propositional subformulas, in order
  for (int node : pb.formula.StateSubformulas())
    if (pb.formula.LiteralsUnder(node).size() == 40 || pb.formula.LiteralsUnder(node).size() == 20) nodes.push_back(node);
  ASSERT_EQ(nodes.size(), 2u);
  const AbstractPath path = Path({{nodes[0]}, {nodes[0], nodes[1]}}, 1);
  ConvexStage stage(pb);
  ConvexStage::Options o;
  o.disjunctions = D::kAuto;
  o.max_binaries = 0;
  o.time_budget = 60;
  const ConvexStage::Result r = stage.Solve(path, o);
  ASSERT_EQ(r.status, ConvexStage::Status::kFeasible) << r.message;
  EXPECT_EQ(r.milp_solves, 0);
  ASSERT_EQ(r.durations.size(), 2u);
  EXPECT_LE(r.durations[0], 8) << r.lp_solves << " LPs";
  ASSERT_TRUE(r.plan.has_value());
  EXPECT_TRUE(VerifyPlan(pb, *r.plan).valid);
}

TEST(ConvexMilp, TooManyBinariesFallsBackAndSaysSo) {
  const Team t = SwapTeam();
  const AbstractPath path = Path({{t.separation}, {t.separation, t.goal}}, 1);  // (G: a lasso, hovering at the goals)
  ConvexStage stage(t.pb);
  ConvexStage::Options o;
  o.disjunctions = D::kMilp;
  o.max_binaries = 3;  // one violated pair at one position needs 4
  const ConvexStage::Result r = stage.Solve(path, o);
  EXPECT_EQ(r.status, ConvexStage::Status::kFailed);  // today's path for a DNF of 4096: the cell fails
  EXPECT_NE(r.message.find("exceed 3 binaries"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("more than 64 disjuncts"), std::string::npos) << r.message;
  // A small DNF under kMilp falls back to the LP disjunct choice, which solves it.
  const Problem line = SpecFromText(Robots(1, 1, {0}, 20,
                                           "  far: {h: [-1], a: -4.5}\n  beyond: {h: [-1], a: -30}\n",
                                           "F (far | beyond)"));
  int node = -1;
  for (int s : line.formula.StateSubformulas())
    if (line.formula.LiteralsUnder(s).size() == 2) node = s;
  ASSERT_GE(node, 0);
  ConvexStage small(line);
  ConvexStage::Options m;
  m.disjunctions = D::kMilp;
  m.max_binaries = 0;
  const ConvexStage::Result f = small.Solve(Path({{}, {node}}), m);
  ASSERT_EQ(f.status, ConvexStage::Status::kFeasible) << f.message;
  EXPECT_EQ(f.milp_solves, 0);
  m.max_binaries = 20000;
  const ConvexStage::Result g = small.Solve(Path({{}, {node}}), m);
  ASSERT_EQ(g.status, ConvexStage::Status::kFeasible) << g.message;
  EXPECT_GT(g.milp_solves, 0);
  EXPECT_EQ(g.durations, f.durations);  // the MILP and the LP disjunct choice agree
}

TEST(ConvexMilp, MilpAndLpAgreeWithoutDisjunction) {
  // One robot, a convex cell: the MILP path has nothing to encode and gives the LP's answer.
  const Problem pb = SpecFromText(Robots(1, 1, {0}, 20, "  far: {h: [-1], a: -4.5}\n", "F far"));
  const int far = pb.predicates[pb.PredicateIndex("far")].node;
  ConvexStage stage(pb);
  ConvexStage::Options lp, milp;
  lp.disjunctions = D::kDnf;
  milp.disjunctions = D::kMilp;
  const ConvexStage::Result a = stage.Solve(Path({{}, {far}}), lp), b = stage.Solve(Path({{}, {far}}), milp);
  ASSERT_EQ(a.status, ConvexStage::Status::kFeasible);
  ASSERT_EQ(b.status, ConvexStage::Status::kFeasible);
  EXPECT_EQ(a.durations, b.durations);
  EXPECT_EQ(b.milp_solves, 0);
  // The MIP solvers on an LP (no binaries) and on an infeasible one agree with the LP solver.
  internal::SparseLp q;
  q.objective = Eigen::Vector2d(1, 2);
  q.col_lower = Eigen::Vector2d(0, 0);
  q.col_upper = Eigen::Vector2d(10, 10);
  const int row = q.AddRow(3, 1e30);
  q.Add(row, 0, 1);
  q.Add(row, 1, 1);
  const internal::SparseLpResult ref = internal::SolveSparseLp(q, internal::SparseLpSolver::kGlpk);
  ASSERT_EQ(ref.status, internal::SparseLpStatus::kOptimal);
  for (auto s : {internal::SparseMilpSolver::kGlpk, internal::SparseMilpSolver::kCbc}) {
    const internal::SparseMilpResult m = internal::SolveSparseMilp(q, {}, s, 10, false, nullptr);
    ASSERT_EQ(m.status, internal::SparseMilpStatus::kFeasible);
    EXPECT_NEAR(m.x(0), ref.x(0), 1e-7);
    EXPECT_NEAR(m.x(1), ref.x(1), 1e-7);
    internal::SparseLp bad = q;
    const int r2 = bad.AddRow(-1e30, 1);
    bad.Add(r2, 0, 1);
    bad.Add(r2, 1, 1);
    EXPECT_EQ(internal::SolveSparseMilp(bad, {}, s, 10, false, nullptr).status, internal::SparseMilpStatus::kInfeasible);
  }
}

// A market split instance (Cornuejols and Dawande): sum_j a_ij x_j = b_i, x binary, a_ij
// pseudo-random in 0..99, b_i half the row sum. Branch and bound needs far longer than 50 ms.
internal::SparseLp MarketSplit(int m, int n, std::vector<int>* binaries) {
  internal::SparseLp lp;
  lp.objective = Eigen::VectorXd::Zero(n);
  lp.col_lower = Eigen::VectorXd::Zero(n);
  lp.col_upper = Eigen::VectorXd::Ones(n);
  unsigned state = 12345;
  for (int i = 0; i < m; ++i) {
    std::vector<int> a(n);
    int sum = 0;
    for (int j = 0; j < n; ++j) {
      state = state * 1103515245u + 12345u;
      a[j] = static_cast<int>((state >> 16) % 100);
      sum += a[j];
    }
    const int r = lp.AddRow(sum / 2, sum / 2);
    for (int j = 0; j < n; ++j) lp.Add(r, j, a[j]);
  }
  for (int j = 0; j < n; ++j) binaries->push_back(j);
  return lp;
}

TEST(ConvexMilp, MipTimeLimitIsAFailureNotAProof) {
  std::vector<int> bin;
  const internal::SparseLp hard = MarketSplit(5, 40, &bin);
  for (auto s : {internal::SparseMilpSolver::kGlpk, internal::SparseMilpSolver::kCbc}) {
    const internal::SparseMilpResult r = internal::SolveSparseMilp(hard, bin, s, 0.05, true, nullptr);
    EXPECT_EQ(r.status, internal::SparseMilpStatus::kTimeLimit);
    EXPECT_FALSE(r.interrupted);
  }
  std::atomic<bool> stop{true};
  for (auto s : {internal::SparseMilpSolver::kGlpk, internal::SparseMilpSolver::kCbc}) {
    const internal::SparseMilpResult g = internal::SolveSparseMilp(hard, bin, s, 10, true, &stop);
    EXPECT_EQ(g.status, internal::SparseMilpStatus::kTimeLimit);
    EXPECT_TRUE(g.interrupted);
  }
  // In the stage: 12 robots on [0, 10], each pair at least 1 apart (they need 11): no MILP
  // answer within 50 ms is a failed probe with that reason, never kInfeasible.
  const int k = 12;
  std::ostringstream preds;
  std::string sep;
  std::vector<double> start;
  for (int i = 1; i <= k; ++i) start.push_back(0.8 * (i - 1));
  for (int i = 1; i <= k; ++i)
    for (int j = i + 1; j <= k; ++j) {
      for (int sgn : {1, -1}) {
        preds << "  s" << i << "_" << j << (sgn > 0 ? "p" : "m") << ": {h: [";
        for (int c = 1; c <= k; ++c) preds << (c > 1 ? ", " : "") << (c == i ? -sgn : c == j ? sgn : 0);
        preds << "], a: -1}\n";
      }
      sep += std::string(sep.empty() ? "" : " & ") + "(s" + std::to_string(i) + "_" + std::to_string(j) + "p | s" +
             std::to_string(i) + "_" + std::to_string(j) + "m)";
    }
  const Problem pb = SpecFromText(Robots(k, 1, start, 10, preds.str(), "F (" + sep + ")"));
  int node = -1;
  for (int s : pb.formula.StateSubformulas())
    if (pb.formula.LiteralsUnder(s).size() == static_cast<std::size_t>(k * (k - 1))) node = s;
  ASSERT_GE(node, 0);
  ConvexStage stage(pb);
  ConvexStage::Options o;
  o.disjunctions = D::kMilp;
  o.milp_time_limit = 0.05;
  const ConvexStage::Result r = stage.SolveWithDurations(Path({{}, {node}}), {3, 1}, o);
  EXPECT_EQ(r.status, ConvexStage::Status::kFailed) << r.message;
  EXPECT_NE(r.message.find("hit its time limit"), std::string::npos) << r.message;
  EXPECT_GT(r.milp_solves, 0);
}

}  // namespace
}  // namespace idprtl

namespace idprtl {
namespace {

TEST(ConvexMilp, PlanStatsCarryTheConvexProgram) {
  PlanFile f;
  f.status = PlanStatus::kUnknown;
  f.reason = "time limit";
  f.stats.convex_program = "milp";
  const std::string text = PlanFileToJson(f);
  EXPECT_NE(text.find("\"convex_program\": \"milp\""), std::string::npos) << text;
  EXPECT_EQ(ParsePlanFile(text, "plan.json").stats.convex_program, "milp");
  f.stats.convex_program.clear();  // the convex stage never ran: no key
  EXPECT_EQ(PlanFileToJson(f).find("convex_program"), std::string::npos);
}

}  // namespace
}  // namespace idprtl
