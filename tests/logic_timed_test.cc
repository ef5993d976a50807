// Time bounds (spec v1.2): the parser's intervals and their errors, the printer, the NNF
// dualities with their intervals, bounded operators on lassos against a brute-force
// evaluator, and the soundness of the untimed over-approximation (Formula::Untimed).

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/ltl.h"
#include "timed_random.h"

namespace idprtl {
namespace {

constexpr int kInf = kInfiniteBound;
using testing::Evaluate;
using testing::Lasso;
using testing::RandomFormula;
using testing::RandomLasso;

// Predicates a, b, c are atoms 0..2.
struct Parsed {
  Formula f;
  FormulaParseError error;
  bool ok = false;
};
Parsed Parse(const std::string& text) {
  Parsed p;
  auto lookup = [](const std::string& name, bool negated, Formula& f) -> int {
    if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'c') return f.Lit({name[0] - 'a', negated});
    return -1;
  };
  p.ok = ParseFormula(text, lookup, &p.f, &p.error);
  return p;
}
std::string Error(const std::string& text) {
  Parsed p = Parse(text);
  EXPECT_FALSE(p.ok) << "'" << text << "' parsed";
  return p.error.message;
}
const std::vector<std::string> kNames = {"a", "b", "c"};
std::string Print(const Formula& f) { return f.ToString(kNames); }

TEST(TimedParser, IntervalsOnEachOperator) {
  Parsed p = Parse("F[2,5] a");
  ASSERT_TRUE(p.ok) << p.error.message;
  Formula& f = p.f;
  EXPECT_EQ(f.root(), f.Until(f.True(), f.Lit({0, false}), 2, 5));
  p = Parse("a U[0,7] b");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Until(p.f.Lit({0, false}), p.f.Lit({1, false}), 0, 7));
  p = Parse("G[3,inf] a");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Release(p.f.False(), p.f.Lit({0, false}), 3, kInf));
  p = Parse("a R [ 1 , 4 ] b");  // spaces anywhere
  ASSERT_TRUE(p.ok) << p.error.message;
  EXPECT_EQ(p.f.root(), p.f.Release(p.f.Lit({0, false}), p.f.Lit({1, false}), 1, 4));
  p = Parse("F[0,1000000] a");  // the largest bound
  ASSERT_TRUE(p.ok) << p.error.message;
  EXPECT_EQ(p.f.node(p.f.root()).hi, 1000000);
}

TEST(TimedParser, UnboundedIntervalIsTheV11Operator) {
  // [0,inf] is the v1.1 operator itself: the same node, untimed.
  for (const auto& [timed, plain] : std::vector<std::pair<std::string, std::string>>{
           {"F[0,inf] a", "F a"}, {"G[0,inf] a", "G a"}, {"a U[0,inf] b", "a U b"}, {"a R[0,inf] b", "a R b"}}) {
    Parsed x = Parse(timed), y = Parse(plain);
    ASSERT_TRUE(x.ok && y.ok);
    EXPECT_EQ(x.f.size(), y.f.size()) << timed;
    EXPECT_EQ(x.f.root(), y.f.root()) << timed;
    EXPECT_FALSE(x.f.IsTimed()) << timed;
    EXPECT_EQ(Print(x.f), plain);
    const FormulaNode& n = x.f.node(x.f.root());
    EXPECT_EQ(n.lo, 0);
    EXPECT_EQ(n.hi, kInf);
  }
}

TEST(TimedParser, PrecedenceIsThatOfTheUntimedOperators) {
  Parsed p = Parse("F[0,3] a & b");
  ASSERT_TRUE(p.ok);
  Formula& f = p.f;
  EXPECT_EQ(f.root(), f.And(f.Until(f.True(), f.Lit({0, false}), 0, 3), f.Lit({1, false})));
  p = Parse("a U[1,2] b U[0,5] c");  // right associative
  ASSERT_TRUE(p.ok);
  Formula& g = p.f;
  EXPECT_EQ(g.root(), g.Until(g.Lit({0, false}), g.Until(g.Lit({1, false}), g.Lit({2, false}), 0, 5), 1, 2));
}

TEST(TimedParser, ErrorsNameTheirColumn) {
  EXPECT_EQ(Error("F[5,3] a"), "empty time bound [5,3]: the lower bound is above the upper bound at column 5");
  EXPECT_EQ(Error("F[-1,3] a"), "negative time bound '-1' at column 3");
  EXPECT_EQ(Error("a U[0,-2] b"), "negative time bound '-2' at column 7");
  EXPECT_EQ(Error("F[0,2.5] a"), "time bound '2.5' is not an integer at column 5");
  EXPECT_EQ(Error("G[1e2,300] a"), "time bound '1e2' is not an integer at column 3");
  EXPECT_EQ(Error("F[0,1000001] a"), "time bound 1000001 is above 1000000 (10^6) at column 5");
  EXPECT_EQ(Error("F[0,99999999999999999999] a"),
            "time bound 99999999999999999999 is above 1000000 (10^6) at column 5");
  EXPECT_EQ(Error("F[0,5 a"), "expected ']' to close the time bound '[' at column 2, found 'a' at column 7");
  EXPECT_EQ(Error("F[0,5"), "expected ']' to close the time bound '[' at column 2, found end of formula at column 6");
  EXPECT_EQ(Error("F[0 5] a"), "expected ',' in the time bound at column 2, found '5' at column 5");
  EXPECT_EQ(Error("F[inf,5] a"),
            "expected the lower time bound (a non-negative integer), found 'inf' at column 3");
  EXPECT_EQ(Error("F[0,] a"),
            "expected the upper time bound (a non-negative integer or 'inf'), found ']' at column 5");
  EXPECT_EQ(Error("a U[1,2]"), "unexpected end of formula at column 9");
  EXPECT_EQ(Error("a & 3"), "unexpected '3' at column 5");
  EXPECT_EQ(Error("X a"), "'X' (next) is not allowed: PRTL formulas are stutter-invariant at column 1");
}

TEST(TimedNnf, DualitiesCarryTheInterval) {
  Parsed p = Parse("!F[1,4] a");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Release(p.f.False(), p.f.Lit({0, true}), 1, 4));
  p = Parse("!G[2,inf] a");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Until(p.f.True(), p.f.Lit({0, true}), 2, kInf));
  p = Parse("!(a U[1,3] b)");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Release(p.f.Lit({0, true}), p.f.Lit({1, true}), 1, 3));
  p = Parse("!(a R[0,9] b)");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.Until(p.f.Lit({0, true}), p.f.Lit({1, true}), 0, 9));
  p = Parse("!(a -> F[1,2] b)");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.f.root(), p.f.And(p.f.Lit({0, false}), p.f.Release(p.f.False(), p.f.Lit({1, true}), 1, 2)));
  EXPECT_EQ(Print(p.f), "a & G[1,2] !b");
}

TEST(TimedPrinter, PrintsIntervalsAndUnboundedAsBefore) {
  for (const char* text : {"F[2,5] a", "G[0,3] !b", "a U[1,inf] b", "a R[2,9] (b | c)",
                                  "G F[0,60] a", "F[0,150] a & F[0,300] b", "(a U[1,2] b) U c",
                                  "F a & G[4,4] b", "!a U b"}) {
    Parsed p = Parse(text);
    ASSERT_TRUE(p.ok) << text << ": " << p.error.message;
    EXPECT_EQ(Print(p.f), text);
  }
  // [0,0] is the position itself.
  Parsed p = Parse("F[0,0] a | G[0,0] b");
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(Print(p.f), "a | b");
}

// ---------------------------------------------------------------------------------------------
// Random timed formulas and lassos.

// The semantics read off the contract, position by position along the run: the j-th
// successor of k; without a loop positions past the end satisfy nothing (a bounded operator
// needs its witness and its window within the plan, U must be fulfilled and R released by
// the end). Windows without upper bound are walked two laps past their start (past that the
// run repeats). Shares nothing with ltl.cc.
class BruteForce {
 public:
  BruteForce(const Formula& f, const Lasso& l) : f_(f), l_(l) {}
  bool Holds(int node, int k) {
    auto key = std::make_pair(node, k);
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    const bool v = Eval(node, k);
    memo_[key] = v;
    return v;
  }

 private:
  int Succ(int p) const {  // -1: past the end
    if (p < 0) return -1;
    if (p + 1 < l_.length) return p + 1;
    return l_.loop ? *l_.loop : -1;
  }
  bool Eval(int node, int k) {
    const FormulaNode& n = f_.node(node);
    switch (n.kind) {
      case NodeKind::kTrue: return true;
      case NodeKind::kFalse: return false;
      case NodeKind::kLiteral: return (l_.val[k][n.literal.atom] != 0) != n.literal.negated;
      case NodeKind::kAnd: return Holds(n.left, k) && Holds(n.right, k);
      case NodeKind::kOr: return Holds(n.left, k) || Holds(n.right, k);
      case NodeKind::kUntil:
      case NodeKind::kRelease: break;
    }
    const long long last = n.hi == kInf ? static_cast<long long>(n.lo) + 2 * l_.length + 2 : n.hi;
    int p = k;
    for (long long j = 0; j <= last; ++j, p = Succ(p)) {
      if (n.kind == NodeKind::kUntil) {
        if (p < 0) return false;
        if (j >= n.lo && Holds(n.right, p)) return true;
        if (!Holds(n.left, p)) return false;
      } else {
        if (p < 0) return false;
        if (j >= n.lo && !Holds(n.right, p)) return false;
        if (Holds(n.left, p)) return true;
      }
    }
    return n.kind == NodeKind::kRelease;  // U: no witness; R: the whole window held
  }
  const Formula& f_;
  const Lasso& l_;
  std::map<std::pair<int, int>, bool> memo_;
};

std::string Describe(const Formula& f, const Lasso& l) {
  std::string s = Print(f) + " on " + std::to_string(l.length) + " positions, loop " +
                  (l.loop ? std::to_string(*l.loop) : std::string("none")) + ":";
  for (const auto& v : l.val) s += " " + std::string(v[0] ? "a" : "") + (v[1] ? "b" : "") + (v[2] ? "c" : "") + ";";
  return s;
}

TEST(TimedLasso, WindowsWrapIntoTheLoopAndEndWithThePlan) {
  // Positions 0 1 2 3, loop from 2: the run is 0 1 2 3 2 3 2 3 ...; `a` only at 2.
  Lasso l;
  l.length = 4;
  l.loop = 2;
  l.val = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}};
  auto holds = [&](const std::string& text, int k) {
    Parsed p = Parse(text);
    EXPECT_TRUE(p.ok) << text;
    return Evaluate(p.f, l).Holds(p.f.root(), k);
  };
  EXPECT_FALSE(holds("F[3,3] a", 0));  // position 3
  EXPECT_TRUE(holds("F[4,4] a", 0));   // the 4th successor: 2 again
  EXPECT_TRUE(holds("F[3,5] a", 0));
  EXPECT_TRUE(holds("F[1000000,1000000] a", 0));  // even: position 2
  EXPECT_FALSE(holds("F[999999,999999] a", 0));   // odd: position 3
  EXPECT_TRUE(holds("G[0,inf] F[0,1] a", 2));
  EXPECT_FALSE(holds("G[0,inf] F[0,0] a", 2));
  // Without a loop (H = 3): windows past position 3 fail, even where nothing could break.
  l.loop.reset();
  l.val = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  EXPECT_TRUE(holds("G[0,3] a", 0));
  EXPECT_FALSE(holds("G[0,3] a", 1));  // needs position 4
  EXPECT_TRUE(holds("F[3,3] a", 0));
  EXPECT_FALSE(holds("F[3,9] a", 1));  // the witness would be past the end
  EXPECT_FALSE(holds("F[4,4] (a | !a)", 0));
  EXPECT_TRUE(holds("b R[0,3] a", 0));
  EXPECT_FALSE(holds("b R[0,4] a", 0));
}

TEST(TimedLasso, MatchesBruteForceOnRandomFormulasAndLassos) {
  std::mt19937 rng(27);
  int timed = 0, held = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    f.set_root(RandomFormula(f, rng, 1 + trial % 4));
    if (f.IsTimed()) ++timed;
    const Lasso l = RandomLasso(rng);
    const LassoEvaluation ev = Evaluate(f, l);
    BruteForce bf(f, l);
    for (int id : f.Reachable())
      for (int k = 0; k < l.length; ++k) {
        const bool want = bf.Holds(id, k);
        ASSERT_EQ(ev.Holds(id, k) != 0, want)
            << "trial " << trial << ": '" << f.ToString(id, kNames) << "' at " << k << " in " << Describe(f, l);
      }
    held += ev.Holds();
  }
  EXPECT_GT(timed, 2000);  // the generator does make timed formulas
  EXPECT_GT(held, 400);    // and both verdicts
  EXPECT_LT(held, 3600);
}

TEST(TimedUntimed, OverApproximationIsSoundOnRandomFormulasAndLassos) {
  std::mt19937 rng(1227);
  int timed_held = 0, untimed_only = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    f.set_root(RandomFormula(f, rng, 1 + trial % 4));
    const Formula u = f.Untimed();
    EXPECT_FALSE(u.IsTimed());
    // Every node keeps its index (predicates' nodes stay valid).
    ASSERT_GE(u.size(), f.size());
    for (int i = 0; i < f.size(); ++i) {
      EXPECT_EQ(u.node(i).kind, f.node(i).kind);
      EXPECT_EQ(u.node(i).left, f.node(i).left);
      EXPECT_EQ(u.node(i).right, f.node(i).right);
    }
    if (!f.IsTimed()) {
      EXPECT_EQ(u.root(), f.root());
    }
    const Lasso l = RandomLasso(rng);
    const LassoEvaluation timed = Evaluate(f, l), untimed = Evaluate(u, l);
    for (int k = 0; k < l.length; ++k) {
      if (!timed.Holds(f.root(), k)) {
        untimed_only += untimed.Holds(u.root(), k) ? 1 : 0;
        continue;
      }
      ++timed_held;
      ASSERT_TRUE(untimed.Holds(u.root(), k))
          << "'" << Print(f) << "' holds at " << k << " but '" << Print(u) << "' does not, in " << Describe(f, l);
    }
  }
  EXPECT_GT(timed_held, 1000);
  EXPECT_GT(untimed_only, 100);  // an over-approximation, not the same formula
}

TEST(TimedUntimed, SharedWindowsAreAnEquivalenceOnRandomFormulasAndLassos) {
  // ShareWindows rewrites conjunctions with a G[0,b]; conjunctions of several random
  // conjuncts make such windows common.
  std::mt19937 rng(1224);
  int changed = 0, held = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    int root = f.Release(f.False(), RandomFormula(f, rng, 1), 0,
                         trial % 3 ? 4 + trial % 9 : kInfiniteBound);  // a window
    for (int c = 0; c < 1 + trial % 3; ++c) root = f.And(root, RandomFormula(f, rng, 1 + trial % 3));
    if (trial % 5 == 0) root = f.Until(RandomFormula(f, rng, 1), root, 0, 6);  // nested
    f.set_root(root);
    Formula g = f;
    g.set_root(g.ShareWindows(root));
    changed += g.root() != f.root() ? 1 : 0;
    const Lasso l = RandomLasso(rng);
    const LassoEvaluation a = Evaluate(f, l), b = Evaluate(g, l);
    for (int k = 0; k < l.length; ++k) {
      held += a.Holds(f.root(), k) ? 1 : 0;
      ASSERT_EQ(a.Holds(f.root(), k), b.Holds(g.root(), k))
          << "'" << Print(f) << "' and '" << Print(g) << "' at " << k << " in " << Describe(f, l);
    }
  }
  EXPECT_GT(changed, 800);
  EXPECT_GT(held, 500);
}

TEST(TimedUntimed, ReplacementsAsDocumented) {
  auto untimed = [](const std::string& text) {
    Parsed p = Parse(text);
    EXPECT_TRUE(p.ok) << text;
    return Print(p.f.Untimed());
  };
  EXPECT_EQ(untimed("F[2,5] a"), "F a");
  EXPECT_EQ(untimed("a U[2,5] b"), "a U b");
  EXPECT_EQ(untimed("G[2,5] a"), "F a");
  EXPECT_EQ(untimed("a R[2,5] b"), "F (a | b)");
  EXPECT_EQ(untimed("G[0,5] a"), "a");  // j = 0 is in the window: the first position
  EXPECT_EQ(untimed("a R[0,5] b"), "b");
  EXPECT_EQ(untimed("G F[0,60] a"), "G F a");
  EXPECT_EQ(untimed("F[0,150] a & F[2,300] b"), "F a & F b");
  // Shared windows: positions 0..b' of a timed operator inside an always's window keep it.
  EXPECT_EQ(untimed("F[0,150] a & F[0,300] b & G !c"), "!c U (a & !c) & !c U (b & !c) & G !c");
  EXPECT_EQ(untimed("G[0,60] !c & F[0,40] a & b U[0,60] a"), "!c & !c U (a & !c) & (b & !c) U (a & !c)");
  EXPECT_EQ(untimed("G[0,30] !c & F[0,40] a"), "!c & F a");  // 40 > 30: not inside
  EXPECT_EQ(untimed("G[5,60] !c & F[0,40] a"), "F !c & F a");  // the window starts at 5
  EXPECT_EQ(untimed("G !c & F a & F[0,9] b"), "G !c & F a & !c U (b & !c)");
  EXPECT_EQ(untimed("!a U b"), "!a U b");
  // The parser makes the untimed nodes already (unreachable from the timed root), so a cell
  // of the untimed formula (`a | b` here) is a node of the parsed formula too.
  Parsed p = Parse("a R[2,5] b");
  ASSERT_TRUE(p.ok);
  const Formula u = p.f.Untimed();
  EXPECT_EQ(u.size(), p.f.size());
  EXPECT_EQ(Print(p.f), "a R[2,5] b");
  EXPECT_EQ(u.node(u.node(u.root()).right).kind, NodeKind::kOr);
}

}  // namespace
}  // namespace idprtl
