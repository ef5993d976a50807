// Soundness and completeness of the discrete layer at each bound, against brute force:
// random small problems, every lasso of the explicit abstraction (ExplicitAbstraction: its
// own Z3 query per cell and per transition, apart from the BMC encoding) up to bound 4,
// checked with the LTL evaluator; the BMC must find a path at bound K exactly when brute
// force finds one, and never return a blocked lasso again.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "idprtl/abstraction.h"
#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/ltl.h"
#include "test_util.h"

namespace idprtl {
namespace {

using Cell = std::vector<int>;

// Identity of a lasso: finite or not, and its destuttered sequence (merged from position 1
// on), unrolled far enough to tell apart any two lassos of at most 5 positions.
using Key = std::pair<bool, std::vector<Cell>>;

Key KeyOf(const std::vector<Cell>& cells, std::optional<int> loop) {
  std::vector<Cell> out;
  const int n = static_cast<int>(cells.size());
  const int steps = loop ? 64 : n;
  for (int i = 0, k = 0; i < steps; ++i) {
    const Cell& c = cells[k];
    if (!(out.size() >= 2 && out.back() == c)) out.push_back(c);
    if (out.size() >= 24) break;
    k = k + 1 < n ? k + 1 : (loop ? *loop : n);
    if (k == n) break;
  }
  return {loop.has_value(), out};
}

bool Holds(const Formula& f, const std::vector<Cell>& cells, std::optional<int> loop) {
  return HoldsOnLasso(f, static_cast<int>(cells.size()), loop, LeafLevel::kStateSubformulas,
                      [&](int node, int k) {
                        if (f.node(node).kind == NodeKind::kTrue) return true;
                        return std::binary_search(cells[k].begin(), cells[k].end(), node);
                      });
}

// Every satisfying lasso of the explicit abstraction up to bound `max_bound`, by key, with
// the smallest bound that encodes it (a loop of n positions needs K = n, a finite path of n
// positions K = n - 1).
std::map<Key, int> BruteForce(const Problem& p, const ExplicitAbstraction& abs, int max_bound) {
  std::map<Key, int> found;
  const auto& cells = abs.cells();
  std::vector<int> seq;  // cell indices of positions 1..
  auto labels_of = [&]() {
    std::vector<Cell> out{abs.initial_label()};
    for (int i : seq) out.push_back(cells[i]);
    return out;
  };
  auto record = [&](const std::vector<Cell>& lasso, std::optional<int> loop, int bound) {
    if (!Holds(p.formula, lasso, loop)) return;
    Key key = KeyOf(lasso, loop);
    auto it = found.find(key);
    if (it == found.end() || it->second > bound) found[key] = bound;
  };
  std::function<void()> extend = [&]() {
    const int positions = 1 + static_cast<int>(seq.size());
    const std::vector<Cell> lasso = labels_of();
    if (positions - 1 <= max_bound) record(lasso, std::nullopt, positions - 1);
    if (positions <= max_bound && !seq.empty()) {
      for (int J = 1; J < positions; ++J) {  // close the loop: last -> position J
        const auto& succ = abs.successors()[seq.back()];
        if (std::binary_search(succ.begin(), succ.end(), seq[J - 1])) record(lasso, J, positions);
      }
    }
    if (positions - 1 >= max_bound) return;
    const std::vector<int>& next =
        seq.empty() ? abs.initial_successors() : abs.successors()[seq.back()];
    for (int c : next) {
      seq.push_back(c);
      extend();
      seq.pop_back();
    }
  };
  extend();
  return found;
}

std::string CellText(const Cell& c) {
  std::string out = "{";
  for (int n : c) out += std::to_string(n) + " ";
  return out + "}";
}

std::string Describe(const std::map<Key, int>& brute, const std::set<Key>& blocked) {
  std::string out;
  for (const auto& [key, bound] : brute) {
    out += (blocked.count(key) ? "blocked " : "        ") +
           std::string(key.first ? "loop " : "fin  ") + "bound " + std::to_string(bound) + ": ";
    for (const Cell& c : key.second) out += CellText(c);
    out += "\n";
  }
  return out;
}

std::string RandomFormula(std::mt19937& rng, int names, int depth) {
  std::uniform_int_distribution<int> pick(0, 9);
  auto name = [&]() {
    std::string n = "p";  // (not "p" + ...: g++ 12 warns falsely with -Wrestrict)
    n += std::to_string(std::uniform_int_distribution<int>(0, names - 1)(rng));
    return n;
  };
  if (depth <= 0) return name();
  const int op = pick(rng);
  auto sub = [&]() { return RandomFormula(rng, names, depth - 1); };
  switch (op) {
    case 0:
      return name();
    case 1:
      return "!" + name();
    case 2:
      return "(" + sub() + " & " + sub() + ")";
    case 3:
      return "(" + sub() + " | " + sub() + ")";
    case 4:
      return "(" + sub() + " U " + sub() + ")";
    case 5:
      return "(" + sub() + " R " + sub() + ")";
    case 6:
      return "F " + sub();
    case 7:
      return "G " + sub();
    case 8:
      return "F G " + sub();
    default:
      return "G F " + sub();
  }
}

// Coordinates on a coarse grid (multiples of 0.5) on purpose: boundaries that coincide and
// steps that exactly reach a face test the exact, strict arithmetic of both sides.
double Grid(std::mt19937& rng, double lo, double hi) {
  const int steps = static_cast<int>((hi - lo) * 2);
  return lo + 0.5 * std::uniform_int_distribution<int>(0, steps)(rng);
}

std::string RandomSpec(std::mt19937& rng, int dims, int predicates, std::string* formula) {
  std::ostringstream s;
  const double size = dims == 1 ? 6.0 : 4.0;
  const double umax = 0.5 * std::uniform_int_distribution<int>(1, 3)(rng);
  s << "name: random\nsystem:\n";
  if (dims == 1) {
    s << "  A: [[1]]\n  B: [[1]]\n  C: [[1]]\n  disturbance: [[0.0001]]\n  noise: [[0.01]]\n"
      << "  input_bounds: {lower: [" << -umax << "], upper: [" << umax << "]}\n"
      << "  state_bounds: {lower: [0], upper: [" << size << "]}\n";
  } else {
    s << "  A: [[1, 0], [0, 1]]\n  B: [[1, 0], [0, 1]]\n  C: [[1, 0], [0, 1]]\n"
      << "  disturbance: {diagonal: [0.0001, 0.0001]}\n  noise: {diagonal: [0.01, 0.01]}\n"
      << "  input_bounds: {lower: [" << -umax << ", " << -umax << "], upper: [" << umax << ", "
      << umax << "]}\n"
      << "  state_bounds: {lower: [0, 0], upper: [" << size << ", " << size << "]}\n";
  }
  s << "initial:\n  mean: [" << Grid(rng, 0, size);
  if (dims == 2) s << ", " << Grid(rng, 0, size);
  const double variance = std::uniform_int_distribution<int>(0, 2)(rng) == 0 ? 0.04 : 0.0;
  s << "]\n  covariance: "
    << (dims == 1
            ? "[[" + std::to_string(variance) + "]]"
            : "{diagonal: [" + std::to_string(variance) + ", " + std::to_string(variance) + "]}")
    << "\n";
  s << "predicates:\n";
  for (int i = 0; i < predicates; ++i) {
    s << "  p" << i << ": ";
    if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) {
      // Half-space h'x <= a with a small integer normal.
      std::uniform_int_distribution<int> coef(-2, 2);
      int h0 = coef(rng), h1 = dims == 2 ? coef(rng) : 0;
      if (h0 == 0 && h1 == 0) h0 = 1;
      s << "{h: [" << h0 << (dims == 2 ? ", " + std::to_string(h1) : "")
        << "], a: " << Grid(rng, -1, size) << "}\n";
    } else {
      double lo0 = Grid(rng, 0, size - 0.5), hi0 = lo0 + Grid(rng, 0.5, 2.5);
      s << "{box: {x0: [" << lo0 << ", " << hi0 << "]";
      if (dims == 2) {
        double lo1 = Grid(rng, 0, size - 0.5), hi1 = lo1 + Grid(rng, 0.5, 2.5);
        s << ", x1: [" << lo1 << ", " << hi1 << "]";
      }
      s << "}}\n";
    }
  }
  *formula = RandomFormula(rng, predicates, std::uniform_int_distribution<int>(1, 4)(rng));
  s << "formula: \"" << *formula << "\"\n";
  return s.str();
}

// The random tests' instances: 1-D (2-4 predicates) and 2-D (2-3) in turn.
std::string RandomInstance(std::mt19937& rng, int instance, std::string* formula) {
  const int dims = instance % 2 == 0 ? 1 : 2;
  const int predicates = std::uniform_int_distribution<int>(2, dims == 1 ? 4 : 3)(rng);
  return RandomSpec(rng, dims, predicates, formula);
}

TEST(DiscretePlannerRandom, AgreesWithBruteForceAtEveryBoundUpToFour) {
  constexpr int kInstances = 520;
  constexpr int kMaxBound = 4;
  std::mt19937 rng(20261213);
  int with_path = 0, exhausted = 0, blocked_checks = 0, loops = 0, prefix_checks = 0;
  int explicit_first = 0, explicit_answers = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int instance = 0; instance < kInstances; ++instance) {
    std::string formula;
    const std::string spec = RandomInstance(rng, instance, &formula);
    SCOPED_TRACE("instance " + std::to_string(instance) + "\n" + spec);
    Problem p;
    try {
      p = testing::SpecFromText(spec);
    } catch (const std::exception& e) {
      FAIL() << "generator wrote a bad spec: " << e.what();
    }
    ExplicitAbstraction abs(p);
    std::map<Key, int> brute = BruteForce(p, abs, kMaxBound);

    DiscretePlanner::Options o;
    o.max_bound = kMaxBound;
    // Every bound in turn, or (every other pair of instances) a jump 1 -> 3 -> 4 with the
    // bisection of Options::shortest, which must land on the same smallest bounds.
    const bool jump = (instance / 2) % 2 == 1;
    o.initial_bound = jump ? 1 : 0;
    o.growth = jump ? 3.0 : 1.0;
    o.shortest = jump;
    o.time_budget_seconds = 30;
    // Two instances in three answer the first call with the explicit search, the third with
    // Z3 from the start; later calls (after blocks) are Z3's in every instance.
    o.explicit_first_path = instance % 3 != 0;
    DiscretePlanner planner(p, o);
    std::set<Key> blocked;
    std::optional<AbstractPath> last;
    for (int round = 0; round < 3; ++round) {
      last.reset();
      int expected = -1;  // smallest bound of a lasso not blocked yet
      for (const auto& [key, bound] : brute)
        if (!blocked.count(key) && (expected < 0 || bound < expected)) expected = bound;
      DiscretePlanner::Result r = planner.Next();
      ASSERT_NE(r.status, DiscretePlanner::Status::kUnknown) << r.message;
      if (expected < 0) {
        EXPECT_EQ(r.status, DiscretePlanner::Status::kExhausted)
            << "BMC found a path brute force does not have, round " << round;
        ++exhausted;
        break;
      }
      ASSERT_EQ(r.status, DiscretePlanner::Status::kPath)
          << "brute force has a path at bound " << expected << ", round " << round << "\n"
          << Describe(brute, blocked);
      const AbstractPath& path = *r.path;
      EXPECT_EQ(r.bound, expected) << "round " << round;
      EXPECT_TRUE(Holds(p.formula, path.labels, path.loop));
      EXPECT_TRUE(Holds(p.formula, path.required, path.loop));
      const Key key = KeyOf(path.labels, path.loop);
      EXPECT_TRUE(brute.count(key)) << "not a lasso of the explicit abstraction, round " << round;
      EXPECT_FALSE(blocked.count(key)) << "a blocked lasso came back, round " << round;
      if (round == 0) ++with_path;
      if (round == 0 && o.explicit_first_path) {
        ++explicit_first;
        if (r.message.find("(explicit search, ") != std::string::npos) ++explicit_answers;
      }
      if (round > 0) EXPECT_EQ(r.message.find("explicit search"), std::string::npos) << r.message;
      if (round > 0) ++blocked_checks;
      if (path.loop) ++loops;
      blocked.insert(key);
      last = path;
      planner.Block(Counterexample::ExactLasso(path));
    }
    if (HasFatalFailure() || HasFailure()) return;
    if (last) {
      // Then a prefix block on required sets. A lasso whose first j + 1 cells do not even
      // contain the failed sets stays available; no answer may require the failed sets.
      const int j = std::uniform_int_distribution<int>(0, last->size() - 1)(rng);
      const std::vector<Cell> failed(last->required.begin(), last->required.begin() + j + 1);
      // Blocks are on the merged required sets (consecutive equal ones merged, as synthesis
      // merges them for the search; the failed cell keeps its own): a path is excluded when
      // its cells split into consecutive runs, each cell of run i containing merged[i].
      std::vector<Cell> merged;
      for (int t = 0; t <= j; ++t)
        if (t == 0 || t == j || failed[t] != merged.back()) merged.push_back(failed[t]);
      auto contains_failed = [&](const std::vector<Cell>& cells) {
        const int runs = static_cast<int>(merged.size());
        auto has = [&](const Cell& c, int g) {
          return std::includes(c.begin(), c.end(), merged[g].begin(), merged[g].end());
        };
        std::vector<char> in(runs, 0);  // in[g]: the current cell can end a split in run g
        for (size_t i = 0; i < cells.size(); ++i) {
          std::vector<char> next(runs, 0);
          for (int g = 0; g < runs; ++g)
            next[g] = has(cells[i], g) && (i == 0 ? g == 0 : in[g] || (g > 0 && in[g - 1]));
          in = next;
          if (in[runs - 1]) return true;
        }
        return false;
      };
      planner.Block(Counterexample::Prefix(*last, j));
      int lower = -1, available = -1;
      for (const auto& [key, bound] : brute) {
        if (blocked.count(key)) continue;
        if (lower < 0 || bound < lower) lower = bound;
        if (!contains_failed(key.second) && (available < 0 || bound < available)) available = bound;
      }
      DiscretePlanner::Result r = planner.Next();
      ASSERT_NE(r.status, DiscretePlanner::Status::kUnknown) << r.message;
      if (available >= 0) {
        ASSERT_EQ(r.status, DiscretePlanner::Status::kPath)
            << "a lasso not touched by the prefix block exists at bound " << available;
      }
      if (r.has_path()) {
        ++prefix_checks;
        const AbstractPath& path = *r.path;
        EXPECT_GE(r.bound, std::max(lower, last->bound));
        if (available >= 0) {
          EXPECT_LE(r.bound, std::max(available, last->bound));
        }
        EXPECT_TRUE(Holds(p.formula, path.required, path.loop));
        const Key key = KeyOf(path.labels, path.loop);
        EXPECT_TRUE(brute.count(key))
            << "not a lasso of the explicit abstraction after a prefix block";
        EXPECT_FALSE(blocked.count(key)) << "a blocked lasso came back after a prefix block";
        EXPECT_FALSE(contains_failed(path.required))
            << "requires a failed prefix (j = " << j << ")";
      }
      if (HasFatalFailure() || HasFailure()) return;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << kInstances << " instances in " << seconds << " s: " << with_path << " with a path, "
            << exhausted << " exhausted runs, " << blocked_checks << " answers after blocking, "
            << loops << " loop paths, " << prefix_checks << " answers after a prefix block, "
            << explicit_answers << " of " << explicit_first
            << " first paths with the explicit search on found by it\n";
  // The generator must exercise both outcomes and loops.
  EXPECT_GT(with_path, kInstances / 10);
  EXPECT_GT(exhausted, kInstances / 10);
  EXPECT_GT(loops, 20);
  EXPECT_GT(prefix_checks, 20);
  // These problems are well inside the explicit search's limits: it must find (nearly) every
  // first path itself, and each of them was checked above against brute force, bound included.
  EXPECT_GE(explicit_answers, explicit_first * 95 / 100);
}

// Is there a satisfying lasso of the explicit abstraction up to bound `max_bound`? Depth
// first, stopping at the first one (the same enumeration as BruteForce).
bool AnyLasso(const Problem& p, const ExplicitAbstraction& abs, int max_bound) {
  const auto& cells = abs.cells();
  std::vector<int> seq;
  std::function<bool()> extend = [&]() -> bool {
    const int positions = 1 + static_cast<int>(seq.size());
    std::vector<Cell> lasso{abs.initial_label()};
    for (int i : seq) lasso.push_back(cells[i]);
    if (Holds(p.formula, lasso, std::nullopt)) return true;
    if (positions <= max_bound && !seq.empty()) {
      const auto& succ = abs.successors()[seq.back()];
      for (int J = 1; J < positions; ++J)
        if (std::binary_search(succ.begin(), succ.end(), seq[J - 1]) && Holds(p.formula, lasso, J)) return true;
    }
    if (positions - 1 >= max_bound) return false;
    const std::vector<int>& next = seq.empty() ? abs.initial_successors() : abs.successors()[seq.back()];
    for (int c : next) {
      seq.push_back(c);
      if (extend()) return true;
      seq.pop_back();
    }
    return false;
  };
  return extend();
}

// The unbounded verdict (emptiness.h, on the exact abstraction: no tolerances, no tightening,
// no refinement) against the explicit abstraction: a witness must be a lasso of it that
// satisfies the formula; "empty" must leave no satisfying lasso up to bound 8, and a
// satisfying lasso up to bound 8 must make it non-empty.
TEST(EmptinessRandom, AgreesWithExplicitEnumerationUpToBoundEight) {
  constexpr int kInstances = 240;
  constexpr int kMaxBound = 8;
  std::mt19937 rng(20261215);
  int empty = 0, nonempty = 0, lasso_witnesses = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int instance = 0; instance < kInstances; ++instance) {
    std::string formula;
    const std::string spec = RandomInstance(rng, instance, &formula);
    SCOPED_TRACE("instance " + std::to_string(instance) + "\n" + spec);
    const Problem p = testing::SpecFromText(spec);
    const ExplicitAbstraction abs(p);
    EmptinessOptions o;
    o.covariance_tightening = false;
    o.verifier_tolerances = false;
    o.refine = false;
    const EmptinessResult r = CheckEmptiness(p, o);
    ASSERT_NE(r.status, EmptinessResult::Status::kTooLarge) << r.message;
    if (r.status == EmptinessResult::Status::kEmpty) {
      ++empty;
      EXPECT_EQ(r.proof, "abstraction-empty");
      EXPECT_FALSE(AnyLasso(p, abs, kMaxBound)) << "empty, but brute force has a lasso";
      continue;
    }
    ++nonempty;
    ASSERT_TRUE(r.witness);
    const AbstractPath& w = *r.witness;
    EXPECT_TRUE(Holds(p.formula, w.labels, w.loop)) << "the witness does not satisfy the formula";
    ASSERT_EQ(w.labels[0], abs.initial_label());
    auto index = [&](const Cell& c) {
      auto it = std::lower_bound(abs.cells().begin(), abs.cells().end(), c);
      return it != abs.cells().end() && *it == c ? static_cast<int>(it - abs.cells().begin()) : -1;
    };
    auto edge = [&](int from, const Cell& to) {
      const int t = index(to);
      const std::vector<int>& succ = from < 0 ? abs.initial_successors() : abs.successors()[from];
      return t >= 0 && std::binary_search(succ.begin(), succ.end(), t);
    };
    for (int k = 1; k < w.size(); ++k)
      EXPECT_TRUE(edge(k == 1 ? -1 : index(w.labels[k - 1]), w.labels[k])) << "no transition into cell " << k;
    if (w.loop) {
      ++lasso_witnesses;
      EXPECT_GE(*w.loop, 1);
      EXPECT_TRUE(edge(index(w.labels.back()), w.labels[*w.loop])) << "the loop does not close";
    }
    if (HasFailure()) return;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << kInstances << " instances in " << seconds << " s: " << empty << " empty, " << nonempty
            << " non-empty (" << lasso_witnesses << " lasso witnesses)\n";
  EXPECT_GT(empty, kInstances / 10);
  EXPECT_GT(nonempty, kInstances / 10);
  EXPECT_GT(lasso_witnesses, 20);
}

// The shortest bound (ShortestRunBound, on the exact abstraction: no tolerances) against the
// BMC's least bound (every bound from 0 in turn, Z3 only, so a first path at bound K means
// none below K): `at_least` must never exceed it (that is what makes "at_least > max_bound"
// a sound bounded answer), must equal it whenever the BMC finds a path and the search
// reports the bound as attained, and must exceed the largest bound tried when the BMC finds
// none. The same with a cap (ShortestRunOptions::max_bound): the same answer up to it.
TEST(ShortestRunRandom, EqualsTheLeastBoundOfTheBmc) {
  constexpr int kInstances = 160;
  constexpr int kMaxBound = 8;
  std::mt19937 rng(20261216);
  int with_path = 0, none = 0, lassos = 0, not_attained = 0, finite = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int instance = 0; instance < kInstances; ++instance) {
    std::string formula;
    const std::string spec = RandomInstance(rng, instance, &formula);
    SCOPED_TRACE("instance " + std::to_string(instance) + "\n" + spec);
    const Problem p = testing::SpecFromText(spec);
    ShortestRunOptions so;
    so.verifier_tolerances = false;
    const ShortestRunResult s = ShortestRunBound(p, so);
    ASSERT_EQ(s.status, ShortestRunResult::Status::kDone) << s.message;

    DiscretePlanner::Options o;
    o.max_bound = kMaxBound;
    o.initial_bound = 0;
    o.growth = 1.0;
    o.explicit_first_path = false;
    o.time_budget_seconds = 30;
    DiscretePlanner planner(p, o);
    const DiscretePlanner::Result r = planner.Next();
    ASSERT_NE(r.status, DiscretePlanner::Status::kUnknown) << r.message;
    if (r.status == DiscretePlanner::Status::kPath) {
      ++with_path;
      EXPECT_LE(s.at_least, r.bound) << s.message;
      if (s.attained) EXPECT_EQ(s.at_least, r.bound) << s.message;
      else ++not_attained;
      (s.lasso ? lassos : finite) += s.at_least == r.bound ? 1 : 0;
    } else {
      ++none;
      EXPECT_GT(s.at_least, kMaxBound) << s.message;
    }
    // Capped at a random bound: the same answer where it is at most the cap, else cap + 1.
    ShortestRunOptions capped = so;
    capped.max_bound = std::uniform_int_distribution<int>(0, kMaxBound)(rng);
    const ShortestRunResult c = ShortestRunBound(p, capped);
    ASSERT_EQ(c.status, ShortestRunResult::Status::kDone) << c.message;
    if (s.at_least <= capped.max_bound) {
      EXPECT_EQ(c.at_least, s.at_least) << c.message;
    } else {
      EXPECT_EQ(c.at_least, capped.max_bound + 1) << c.message;
    }
    if (HasFailure()) return;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << kInstances << " instances in " << seconds << " s: " << with_path << " with a path up to bound "
            << kMaxBound << " (" << finite << " finite, " << lassos << " lassos at the same bound, " << not_attained
            << " not attained), " << none << " without\n";
  EXPECT_GT(with_path, kInstances / 4);
  EXPECT_GT(none, kInstances / 10);
  EXPECT_GT(lassos, 20);
}

}  // namespace
}  // namespace idprtl
