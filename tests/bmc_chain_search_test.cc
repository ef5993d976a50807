// The chain search's internals (src/bmc/explicit_chain_search.cc, chain_implication.h): the
// implications between U/R subformulas that simplify its obligations (sound on every small
// lasso; the ones a sequence needs are found), the give-up above chain_max_terms terms, its
// lassos, and formulas it must not claim a path for.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "bmc/chain_implication.h"
#include "bmc/explicit_first_path.h"
#include "idprtl/belief.h"
#include "idprtl/ltl.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

using internal::SubformulaImplication;
using testing::SpecFromText;

// ---- implications, on formulas over three independent literals a, b, c ----

struct Lits {
  Formula f;
  int a, b, c;
  Lits() : a(f.Lit({0, false})), b(f.Lit({1, false})), c(f.Lit({2, false})) {}
  int F(int x) { return f.Until(f.True(), x); }
  int G(int x) { return f.Release(f.False(), x); }
};

// Every implication the rules claim between the non-propositional nodes of `f` holds on every
// lasso of up to 4 positions (any loop start) and every finite sequence of up to 4 positions
// (the all-literals-false sink after it), at every position, with the three literals free.
// Returns the number of pairs claimed.
int ExpectSoundOnSmallLassos(const Formula& f) {
  SubformulaImplication implication(f);
  std::vector<int> temporal;
  for (int node : f.Reachable())
    if (!f.IsPropositional(node)) temporal.push_back(node);
  std::vector<std::pair<int, int>> claimed;
  for (int x : temporal)
    for (int y : temporal)
      if (x != y && implication.Implies(x, y)) claimed.push_back({x, y});
  int lassos = 0;
  for (int length = 1; length <= 4; ++length) {
    int labellings = 1;
    for (int k = 0; k < length; ++k) labellings *= 8;
    for (int loop = -1; loop < length; ++loop)
      for (int word = 0; word < labellings; ++word) {
        const std::optional<int> loop_start = loop < 0 ? std::nullopt : std::optional<int>(loop);
        const LassoEvaluation ev(f, length, loop_start, LeafLevel::kLiterals, [&](int node, int k) {
          if (f.node(node).kind != NodeKind::kLiteral) return f.node(node).kind == NodeKind::kTrue;
          return ((word >> (3 * k)) >> f.node(node).literal.atom & 1) != 0;
        });
        ++lassos;
        for (const auto& [x, y] : claimed)
          for (int k = 0; k < length; ++k)
            if (ev.Holds(x, k) && !ev.Holds(y, k)) {
              ADD_FAILURE() << "node " << x << " is claimed to imply node " << y << ", but not at position " << k
                            << " of labelling " << word << " (length " << length << ", loop " << loop << ")";
              return static_cast<int>(claimed.size());
            }
      }
  }
  EXPECT_EQ(lassos, 16 + 192 + 2048 + 20480);  // 8^L (L + 1) for L = 1..4
  return static_cast<int>(claimed.size());
}

TEST(ChainImplication, SimplifiesASequence) {
  Lits l;
  Formula& f = l.f;
  const int fc = l.F(l.c);                           // F c
  const int fbc = l.F(f.And(l.b, fc));               // F(b & F c)
  const int fabc = l.F(f.And(l.a, fbc));             // F(a & F(b & F c))
  const int ga = l.G(l.a), fa = l.F(l.a), fga = l.F(ga), gfa = l.G(fa);
  const int a_u_b = f.Until(l.a, l.b), a_u_bc = f.Until(l.a, f.And(l.b, l.c));
  const int a_r_b = f.Release(l.a, l.b);
  f.set_root(f.And(f.And(f.And(fabc, ga), f.And(fga, gfa)), f.And(f.And(a_u_b, a_u_bc), a_r_b)));
  SubformulaImplication implication(f);
  // What a sequence's obligation needs: having visited a, "F(a & F(b & F c)) or F(b & F c)" is
  // the one term F(b & F c).
  EXPECT_TRUE(implication.Implies(fabc, fbc));
  EXPECT_TRUE(implication.Implies(fabc, fc));
  EXPECT_TRUE(implication.Implies(fbc, fc));
  EXPECT_TRUE(implication.Implies(ga, fa));       // G a implies a, a implies F a
  EXPECT_TRUE(implication.Implies(ga, fga));      // g implies f U g
  EXPECT_TRUE(implication.Implies(gfa, fa));      // f R g implies g
  EXPECT_TRUE(implication.Implies(a_u_bc, a_u_b));  // b & c implies a U b
  EXPECT_TRUE(implication.Implies(a_r_b, a_u_b));   // a R b implies b, b implies a U b
  // State subformulas are opaque (compared by identity): a & c is not seen to imply a.
  Lits m;
  const int ac_u_b = m.f.Until(m.f.And(m.a, m.c), m.b), a_u_b2 = m.f.Until(m.a, m.b);
  m.f.set_root(m.f.And(ac_u_b, a_u_b2));
  EXPECT_FALSE(SubformulaImplication(m.f).Implies(ac_u_b, a_u_b2));
  EXPECT_GE(ExpectSoundOnSmallLassos(f), 8);
}

TEST(ChainImplication, DoesNotSimplifyWhatDoesNotFollow) {
  Lits l;
  Formula& f = l.f;
  const int fc = l.F(l.c);
  const int fbc = l.F(f.And(l.b, fc));               // F(b & F c)
  const int fabc = l.F(f.And(l.a, fbc));             // F(a & F(b & F c))
  const int fab = l.F(f.And(l.a, l.F(l.b)));         // F(a & F b)
  const int fba = l.F(f.And(l.b, l.F(l.a)));         // F(b & F a): the other order
  const int fa = l.F(l.a), ga = l.G(l.a), fb = l.F(l.b);
  const int a_u_b = f.Until(l.a, l.b), c_u_b = f.Until(l.c, l.b), a_u_c = f.Until(l.a, l.c);
  const int a_r_b = f.Release(l.a, l.b), fga = l.F(ga), gfa = l.G(fa);
  f.set_root(f.And(f.And(f.And(fabc, fab), f.And(fba, fb)),
                   f.And(f.And(a_u_b, c_u_b), f.And(f.And(a_u_c, a_r_b), f.And(fga, gfa)))));
  SubformulaImplication implication(f);
  EXPECT_FALSE(implication.Implies(fbc, fabc));  // the rest of a sequence is not all of it
  EXPECT_FALSE(implication.Implies(fab, fba));   // an order is not the reverse order
  EXPECT_FALSE(implication.Implies(fba, fab));
  EXPECT_FALSE(implication.Implies(fa, ga));
  EXPECT_FALSE(implication.Implies(fa, fb));
  EXPECT_FALSE(implication.Implies(c_u_b, a_u_b));
  EXPECT_FALSE(implication.Implies(a_u_b, a_u_c));
  EXPECT_FALSE(implication.Implies(a_u_b, a_r_b));
  EXPECT_FALSE(implication.Implies(gfa, fga));
  ExpectSoundOnSmallLassos(f);
}

// ---- the search, on a 1-D single integrator x' = x + u, |u| <= 1, x in [0, 10] ----

std::string Line(const std::string& predicates, const std::string& formula, double x0) {
  return "name: line\nsystem:\n  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n"
         "  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
         "  input_bounds: {lower: [-1], upper: [1]}\n  state_bounds: {lower: [0], upper: [10]}\n"
         "initial:\n  mean: [" + std::to_string(x0) + "]\n  covariance: [[0]]\n"
         "predicates:\n" + predicates + "formula: \"" + formula + "\"\n";
}

std::string Box(const std::string& name, double lo, double hi) {
  return "  " + name + ": {box: {x0: [" + std::to_string(lo) + ", " + std::to_string(hi) + "]}}\n";
}

internal::ExplicitPathSearch Chain(const Problem& p, int max_bound,
                                   const internal::ExplicitPathLimits& limits = internal::ExplicitPathLimits()) {
  const std::vector<int> subformulas = p.formula.StateSubformulas();
  std::vector<char> bits;
  for (int node : subformulas) bits.push_back(HoldsAtBelief(p, node, p.initial));
  return internal::FindExplicitChainPath(p, subformulas, bits, max_bound, limits);
}

// The path's labels satisfy the formula (the LTL evaluator, independent of the progression).
bool Satisfies(const Problem& p, const internal::ExplicitPath& path) {
  return HoldsOnLasso(p.formula, static_cast<int>(path.labels.size()), path.loop, LeafLevel::kStateSubformulas,
                      [&](int node, int k) {
                        for (int l : path.labels[k])
                          if (l == node) return true;
                        return false;
                      });
}

// Index of the first box [lo_i, hi_i] that holds the witness, or -1.
int BoxOf(const Eigen::VectorXd& x, const std::vector<std::pair<double, double>>& boxes) {
  for (size_t i = 0; i < boxes.size(); ++i)
    if (x(0) >= boxes[i].first && x(0) <= boxes[i].second) return static_cast<int>(i);
  return -1;
}

// 20 boxes in order, b1 the farthest (the run passes b20..b2 on its way out, then visits
// them in order on its way back): linear only because the obligation after b1..bk is the one
// term F(b(k+1) & ...); with a single term allowed, the search still finds the path.
TEST(ChainSearch, SequenceKeepsOneTermObligations) {
  const int r = 20;
  std::string predicates, formula;
  std::vector<std::pair<double, double>> boxes;
  for (int i = 1; i <= r; ++i) {
    const double lo = 8.4 - 0.4 * (i - 1);
    boxes.push_back({lo, lo + 0.2});
    predicates += Box("b" + std::to_string(i), lo, lo + 0.2);
  }
  for (int i = r; i >= 1; --i)
    formula = i == r ? "F b" + std::to_string(i) : "F(b" + std::to_string(i) + " & " + formula + ")";
  const Problem p = SpecFromText(Line(predicates, formula, 0.1));
  ASSERT_GT(static_cast<int>(p.formula.StateSubformulas().size()), internal::ExplicitPathLimits().max_subformulas);
  internal::ExplicitPathLimits one;
  one.chain_max_terms = 1;
  const internal::ExplicitPathSearch s = Chain(p, 400, one);
  ASSERT_TRUE(s.path) << s.outcome;
  EXPECT_EQ(s.outcome, "path");
  EXPECT_FALSE(s.path->loop);
  EXPECT_TRUE(Satisfies(p, *s.path));
  // The witnesses enter b1, b2, ..., b20 in this order.
  int next = 0;
  for (const Eigen::VectorXd& x : s.path->witnesses)
    if (next < r && BoxOf(x, boxes) == next) ++next;
  EXPECT_EQ(next, r);
}

// F a1 | ... | F an from outside every box: n alternatives, none implying another.
std::string Alternatives(int n) {
  std::string predicates, formula;
  for (int i = 1; i <= n; ++i) {
    predicates += Box("a" + std::to_string(i), 0.5 * i, 0.5 * i + 0.25);
    formula += (i > 1 ? " | F a" : "F a") + std::to_string(i);
  }
  return Line(predicates, formula, 0.1);
}

TEST(ChainSearch, GivesUpOnAnObligationOfMoreThanEightTerms) {
  ASSERT_EQ(internal::ExplicitPathLimits().chain_max_terms, 8);
  const internal::ExplicitPathSearch nine = Chain(SpecFromText(Alternatives(9)), 40);
  EXPECT_FALSE(nine.path);
  EXPECT_EQ(nine.outcome, "an obligation of more than 8 terms");
  // Eight are kept, and the nearest box is visited.
  const Problem p8 = SpecFromText(Alternatives(8));
  const internal::ExplicitPathSearch eight = Chain(p8, 40);
  ASSERT_TRUE(eight.path) << eight.outcome;
  EXPECT_TRUE(Satisfies(p8, *eight.path));
  // Nine with a limit of nine: the limit, not the formula, ended the search above.
  internal::ExplicitPathLimits nine_terms;
  nine_terms.chain_max_terms = 9;
  const Problem p9 = SpecFromText(Alternatives(9));
  const internal::ExplicitPathSearch nine_allowed = Chain(p9, 40, nine_terms);
  ASSERT_TRUE(nine_allowed.path) << nine_allowed.outcome;
  EXPECT_TRUE(Satisfies(p9, *nine_allowed.path));
}

// G F a & G F b: only a lasso satisfies it; the cycle table's loop passes through both boxes
// and the LTL evaluator accepts the whole lasso.
TEST(ChainSearch, LassoFromTheCycleTableSatisfiesTheFormula) {
  const Problem p = SpecFromText(Line(Box("a", 1, 2) + Box("b", 7, 8) + Box("c", 9.5, 10), "G F a & G F b & G !c", 5.0));
  const internal::ExplicitPathSearch s = Chain(p, 40);
  ASSERT_TRUE(s.path) << s.outcome;
  ASSERT_TRUE(s.path->loop);
  const int loop = *s.path->loop;
  ASSERT_GE(loop, 1);
  ASSERT_LT(loop, static_cast<int>(s.path->labels.size()));
  EXPECT_TRUE(Satisfies(p, *s.path));
  const std::vector<std::pair<double, double>> boxes = {{1, 2}, {7, 8}};
  bool loop_a = false, loop_b = false;
  for (size_t k = loop; k < s.path->witnesses.size(); ++k) {
    loop_a = loop_a || BoxOf(s.path->witnesses[k], boxes) == 0;
    loop_b = loop_b || BoxOf(s.path->witnesses[k], boxes) == 1;
  }
  EXPECT_TRUE(loop_a);
  EXPECT_TRUE(loop_b);
  // A cell 1 wide cannot be crossed in one step of |u| <= 1 from a to b: the loop has cells
  // between them, both ways.
  EXPECT_GE(static_cast<int>(s.path->labels.size()) - loop, 4);
}

// No path exists: the search must not claim one (it never says "no path" either).
TEST(ChainSearch, ClaimsNoPathForAnUnsatisfiableOrder) {
  // a strictly before b and b strictly before a, with disjoint boxes.
  const Problem both = SpecFromText(Line(Box("a", 1, 2) + Box("b", 7, 8), "(!b U a) & (!a U b)", 5.0));
  const internal::ExplicitPathSearch s = Chain(both, 40);
  EXPECT_FALSE(s.path) << "a path of " << s.path->labels.size() << " cells";
  EXPECT_NE(s.outcome, "path");
  // b1 then b2, while after b1 never b2 again: unsatisfiable whatever the geometry.
  const std::string boxes = Box("b1", 1, 2) + Box("b2", 7, 8);
  const Problem never = SpecFromText(Line(boxes, "F(b1 & F b2) & G(!b1 | G !b2)", 0.5));
  const internal::ExplicitPathSearch t = Chain(never, 40);
  EXPECT_FALSE(t.path) << "a path of " << t.path->labels.size() << " cells";
  EXPECT_NE(t.outcome, "path");
  // Both boxes at once: no cell has that label (the boxes are disjoint).
  const Problem at_once = SpecFromText(Line(boxes, "F(b1 & b2) & F b1", 0.5));
  const internal::ExplicitPathSearch v = Chain(at_once, 40);
  EXPECT_FALSE(v.path) << "a path of " << v.path->labels.size() << " cells";
  // The other order (after b2 never b1 again) is found: the formula, not a limit, stops the
  // searches above.
  const Problem other = SpecFromText(Line(boxes, "F(b1 & F b2) & G(!b2 | G !b1)", 0.5));
  const internal::ExplicitPathSearch u = Chain(other, 40);
  ASSERT_TRUE(u.path) << u.outcome;
  EXPECT_TRUE(Satisfies(other, *u.path));
}

// A formula the chain search cannot follow (a 5-robot patrol, 15 state subformulas: G F a_i &
// G F b_i & G !o_i) ends within max(chain_min_lps, chain_lps_per_square n^2) = 450 LPs; before
// the n^2 budget it used all 20,000 (5.7 s) before it gave up. A chain of the same size still
// gets what it needs (the sequence test above: 20 boxes in order).
TEST(ChainSearch, GivesUpWithinItsLpBudgetOnAPatrol) {
  const Problem p = LoadSpec(testing::SourcePath("benchmarks/specs/patrol/patrol_5_layout0.yaml"));
  const internal::ExplicitPathLimits limits;
  const long long n = static_cast<long long>(internal::NonConstantNodes(p.formula, p.formula.StateSubformulas()).size());
  ASSERT_EQ(n, 15);
  const internal::ExplicitPathSearch s = Chain(p, 100000, limits);
  const long long budget = std::max<long long>(limits.chain_min_lps, limits.chain_lps_per_square * n * n);
  EXPECT_LE(s.lps, budget + 1) << s.outcome;
  EXPECT_FALSE(s.path);
}

// An 8-robot patrol with 28 separated pairs (each pair a disjunction of 4 half-spaces): the
// cells' branch and bound settles most of its programs without an LP, so its LP budget did not
// end it: it ran for about 100 s (the solve's time limit of 20 s overrun to 116 s). Now every
// program counts (programs_per_lp per LP of the budget), and a raised stop flag ends it.
TEST(ChainSearch, ProgramsWithoutAnLpCountAndTheStopFlagEndsIt) {
  const Problem p = LoadSpec(testing::SourcePath("benchmarks/specs/patrol_sep/untuned/patrol_sep0.6_8_layout5.yaml"));
  internal::ExplicitPathLimits limits;
  const long long n = static_cast<long long>(internal::NonConstantNodes(p.formula, p.formula.StateSubformulas()).size());
  const long long lps = std::min<long long>(limits.chain_max_lps,
                                            std::max<long long>(limits.chain_min_lps, limits.chain_lps_per_square * n * n));
  const internal::ExplicitPathSearch s = Chain(p, 100000, limits);
  EXPECT_LE(s.programs, limits.programs_per_lp * lps + 1) << s.outcome;
  EXPECT_LE(s.lps, lps + 1) << s.outcome;
  std::atomic<bool> stop{true};
  limits.stop = &stop;
  const internal::ExplicitPathSearch stopped = Chain(p, 100000, limits);
  EXPECT_FALSE(stopped.path);
  EXPECT_LE(stopped.programs, 1024) << stopped.outcome;
}

}  // namespace
}  // namespace idprtl
