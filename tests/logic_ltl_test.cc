// The LTL lasso evaluator against a direct, unoptimized reading of the semantics.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "idprtl/ltl.h"

namespace idprtl {
namespace {

// Leaves are literals over atoms 0..2 (a literal and its negation are independent letters).
constexpr int kLetters = 6;  // (atom, negated) pairs
int LetterOf(const Literal& l) { return 2 * l.atom + (l.negated ? 1 : 0); }

int RandomFormula(Formula& f, std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, depth <= 0 ? 2 : 8);
  switch (pick(rng)) {
    case 0: return f.Lit({static_cast<int>(rng() % 3), static_cast<bool>(rng() % 2)});
    case 1: return f.Lit({static_cast<int>(rng() % 3), false});
    case 2: return rng() % 4 == 0 ? f.True() : f.Lit({static_cast<int>(rng() % 3), true});
    case 3: return f.And(RandomFormula(f, rng, depth - 1), RandomFormula(f, rng, depth - 1));
    case 4: return f.Or(RandomFormula(f, rng, depth - 1), RandomFormula(f, rng, depth - 1));
    case 5: return f.Until(RandomFormula(f, rng, depth - 1), RandomFormula(f, rng, depth - 1));
    case 6: return f.Release(RandomFormula(f, rng, depth - 1), RandomFormula(f, rng, depth - 1));
    case 7: return f.Until(f.True(), RandomFormula(f, rng, depth - 1));
    default: return f.Release(f.False(), RandomFormula(f, rng, depth - 1));
  }
}

// Direct semantics on an infinite ultimately periodic word given as letters[pos] with
// successor function; quantifiers range over the first `horizon` positions from i, which
// covers every distinct suffix of a lasso.
struct Word {
  std::vector<std::vector<char>> letters;  // [pos][letter]
  int loop;                                // loop start (the word is a lasso)
  int Next(int p) const { return p + 1 < (int)letters.size() ? p + 1 : loop; }
};

bool Direct(const Formula& f, int node, const Word& w, int i) {
  const FormulaNode& n = f.node(node);
  const int horizon = 2 * static_cast<int>(w.letters.size()) + 2;
  switch (n.kind) {
    case NodeKind::kTrue: return true;
    case NodeKind::kFalse: return false;
    case NodeKind::kLiteral: return w.letters[i][LetterOf(n.literal)];
    case NodeKind::kAnd: return Direct(f, n.left, w, i) && Direct(f, n.right, w, i);
    case NodeKind::kOr: return Direct(f, n.left, w, i) || Direct(f, n.right, w, i);
    case NodeKind::kUntil: {  // exists j: g at j and f at every k before j
      int p = i;
      for (int step = 0; step < horizon; ++step, p = w.Next(p)) {
        if (Direct(f, n.right, w, p)) return true;
        if (!Direct(f, n.left, w, p)) return false;
      }
      return false;
    }
    case NodeKind::kRelease: {  // for all j: g at j, unless f held at some k < j
      int p = i;
      for (int step = 0; step < horizon; ++step, p = w.Next(p)) {
        if (!Direct(f, n.right, w, p)) return false;
        if (Direct(f, n.left, w, p)) return true;
      }
      return true;
    }
  }
  return false;
}

TEST(LassoEvaluation, AgreesWithDirectSemanticsOnRandomLassos) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 4000; ++trial) {
    Formula f;
    f.set_root(RandomFormula(f, rng, 4));
    const int len = 1 + static_cast<int>(rng() % 6);
    Word w;
    w.loop = static_cast<int>(rng() % len);
    w.letters.assign(len, std::vector<char>(kLetters));
    for (auto& l : w.letters)
      for (auto& c : l) c = rng() % 2;
    LassoEvaluation ev(f, len, w.loop, LeafLevel::kLiterals, [&](int node, int pos) {
      return w.letters[pos][LetterOf(f.node(node).literal)] != 0;
    });
    for (int node : f.Reachable())
      for (int pos = 0; pos < len; ++pos)
        ASSERT_EQ(ev.Holds(node, pos), Direct(f, node, w, pos))
            << "trial " << trial << " node " << node << " pos " << pos;
  }
}

// Finite semantics: a formula holds on a finite word iff it holds for every continuation.
// Brute force over continuations v u^omega with single letters v, u from all valuations of
// two atoms (the all-false letter included).
TEST(LassoEvaluation, FiniteWordsHoldIffEveryContinuationSatisfies) {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 1500; ++trial) {
    Formula f;
    f.set_root(RandomFormula(f, rng, 3));
    const int len = 1 + static_cast<int>(rng() % 4);
    std::vector<std::vector<char>> word(len, std::vector<char>(kLetters));
    for (auto& l : word)
      for (auto& c : l) c = rng() % 2;
    const bool got = HoldsOnLasso(f, len, std::nullopt, LeafLevel::kLiterals, [&](int node, int pos) {
      return word[pos][LetterOf(f.node(node).literal)] != 0;
    });
    bool all = true;
    for (int v = 0; v < (1 << kLetters) && all; v += 1 + static_cast<int>(rng() % 5))
      for (int u = 0; u < (1 << kLetters) && all; u += 1 + static_cast<int>(rng() % 5)) {
        Word w;
        w.letters = word;
        for (int letter : {v, u}) {
          std::vector<char> l(kLetters);
          for (int b = 0; b < kLetters; ++b) l[b] = (letter >> b) & 1;
          w.letters.push_back(l);
        }
        w.loop = len + 1;
        all = Direct(f, f.root(), w, 0);
      }
    // The sampled continuations always include the all-false letter 0 first, so `all`
    // is a valid test of "every continuation" in the only direction that can fail.
    ASSERT_EQ(got, all) << "trial " << trial;
  }
}

TEST(LassoEvaluation, UntilMustBeFulfilledWithinAFiniteWord) {
  Formula f;
  int a = f.Lit({0, false}), b = f.Lit({1, false});
  f.set_root(f.Until(a, b));
  auto leaf = [&](std::vector<std::pair<bool, bool>> w) {
    return [&f, w](int node, int pos) {
      return f.node(node).literal.atom == 0 ? w[pos].first : w[pos].second;
    };
  };
  EXPECT_FALSE(HoldsOnLasso(f, 3, std::nullopt, LeafLevel::kLiterals, leaf({{1, 0}, {1, 0}, {1, 0}})));
  EXPECT_TRUE(HoldsOnLasso(f, 3, std::nullopt, LeafLevel::kLiterals, leaf({{1, 0}, {1, 0}, {0, 1}})));
  // With a loop that never reaches b: still false; with b inside the loop: true.
  EXPECT_FALSE(HoldsOnLasso(f, 3, 1, LeafLevel::kLiterals, leaf({{1, 0}, {1, 0}, {1, 0}})));
  EXPECT_TRUE(HoldsOnLasso(f, 3, 1, LeafLevel::kLiterals, leaf({{1, 0}, {1, 0}, {1, 1}})));
}

TEST(LassoEvaluation, GloballyNeedsALoopOrTrivialBody) {
  Formula f;
  int a = f.Lit({0, false});
  f.set_root(f.Release(f.False(), a));
  auto all_true = [](int, int) { return true; };
  EXPECT_FALSE(HoldsOnLasso(f, 4, std::nullopt, LeafLevel::kLiterals, all_true));
  EXPECT_TRUE(HoldsOnLasso(f, 4, 2, LeafLevel::kLiterals, all_true));
  Formula g;
  g.set_root(g.Until(g.True(), g.True()));  // F true simplifies to true
  EXPECT_TRUE(HoldsOnLasso(g, 1, std::nullopt, LeafLevel::kLiterals, all_true));
}

TEST(LassoEvaluation, StateSubformulaLevelAsksOnlyTheMaximalPropositionalNodes) {
  Formula f;
  int a = f.Lit({0, false}), b = f.Lit({1, false}), c = f.Lit({2, true});
  int ab = f.Or(a, b);
  f.set_root(f.And(f.Release(f.False(), c), f.Until(f.True(), ab)));
  std::vector<int> subs = f.StateSubformulas();
  std::set<int> asked;
  bool holds = HoldsOnLasso(f, 2, 1, LeafLevel::kStateSubformulas, [&](int node, int pos) {
    asked.insert(node);
    return node == c || (node == ab && pos == 1);
  });
  EXPECT_TRUE(holds);
  for (int n : asked) EXPECT_TRUE(std::count(subs.begin(), subs.end(), n)) << n;
  EXPECT_FALSE(asked.count(a));
  EXPECT_FALSE(asked.count(b));
}


// Switching leaves off one at a time (MinimizeRequired's use) gives, after every attempt, the
// answer of a fresh evaluation of the changed leaves, and keeps exactly the removals after
// which the formula still holds.
TEST(LeafRemovalEvaluation, AgreesWithAFreshEvaluationAfterEveryRemoval) {
  std::mt19937 rng(29);
  int kept = 0, undone = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Formula f;
    f.set_root(RandomFormula(f, rng, 4));
    const std::vector<int> leaves = f.StateSubformulas();
    const int length = 1 + static_cast<int>(rng() % 5);
    const std::optional<int> loop =
        rng() % 3 == 0 ? std::nullopt : std::optional<int>(static_cast<int>(rng() % length));
    // Start from every leaf true everywhere (so that the formula usually holds).
    std::vector<std::vector<char>> on(length, std::vector<char>(f.size(), 0));
    for (auto& row : on)
      for (int s : leaves) row[s] = rng() % 5 != 0;
    auto fresh = [&] {
      return HoldsOnLasso(f, length, loop, LeafLevel::kStateSubformulas,
                          [&](int node, int k) { return on[k][node] != 0; });
    };
    if (!fresh()) continue;
    LeafRemovalEvaluation ev(f, length, loop, [&](int node, int k) { return on[k][node] != 0; });
    ASSERT_TRUE(ev.Holds());
    for (int k = 0; k < length; ++k)
      for (int s : leaves) {
        const char before = on[k][s];
        on[k][s] = 0;
        const bool expected = fresh();
        const bool got = ev.TryRemove(s, k);
        ASSERT_EQ(got, expected) << "trial " << trial << " leaf " << s << " position " << k;
        if (!got) on[k][s] = before;  // undone, as TryRemove does
        if (before && got) ++kept;
        if (before && !got) ++undone;
        ASSERT_TRUE(ev.Holds());
      }
  }
  EXPECT_GT(kept, 100);
  EXPECT_GT(undone, 100);
}

}  // namespace
}  // namespace idprtl
