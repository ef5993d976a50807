// Bounded model checking of the belief abstraction (design/abstraction.md) with Z3.
//
// Encoding (docs/discrete_layer.md has the long version). Positions k = 0..K carry
//   label[k][s]  the cell: which state subformulas s hold at the position's means,
//   req[k][s]    a required set, req ⊆ label, on which the formula is evaluated,
//   st[k]        stutter: the cell repeats position k-1 without a transition,
//   init[k]      positions 0..k are all the initial state (position 0 and its stutters),
//   adv[k]       the destuttered index advances at k (a new block of the cell sequence),
// and per transition fresh witnesses z (in R(label[k-1]), or the initial mean exactly),
// u (H u <= c) and y = A z + B u (in R(label[k])). Atoms at the mean are strict linear
// inequalities with exact rational coefficients.
//
// The formula is unrolled with the linear encoding of Latvala, Biere, Heljanko and Junttila
// (LMCS 2006) in positive polarity only (NNF has no negation above literals): [[f]]_k
// implies its one-step expansion, position K+1 stands for the successor of K, and the
// bound-specific constraints (loop selectors l_i meaning "position i-1 is the same state as
// position K", the K+1 copy, the eventualities of U) sit behind an activation literal per
// bound. Everything else is permanent, so learned clauses and blocking clauses carry over.
//
// Internal to the discrete planner (discrete_planner.cc): Z3Planner, the Z3 side of
// DiscretePlanner. Its members are defined by idea: the unrolling and its encoding
// (z3_unrolling.cc), the blocks (z3_blocks.cc) and the checks over the bounds
// (z3_checks.cc). Z3 stays out of include/idprtl/.

#pragma once

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "abstraction/exact_real.h"
#include "bmc/lasso.h"
#include "common/z3_interrupt.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

using Clock = std::chrono::steady_clock;
inline double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The Z3 side of the planner: the incremental unrolling and its blocks.
struct Z3Planner {
  using Options = DiscretePlanner::Options;
  using Status = DiscretePlanner::Status;
  using Statistics = DiscretePlanner::Statistics;
  using Result = DiscretePlanner::Result;

  // Per position of the unrolling.
  struct Position {
    std::vector<z3::expr> label, req;  // per state subformula (by index)
    z3::expr st, init, adv;
    z3::expr self_loop;  // a real transition that repeats the cell (not from the initial state)
    explicit Position(z3::context& c)
        : st(c.bool_val(false)),
          init(c.bool_val(true)),
          adv(c.bool_val(false)),
          self_loop(c.bool_val(false)) {}
  };
  struct Bound {
    z3::expr act;
    std::vector<z3::expr> select;  // select[i], i = 1..K: the loop starts at position i
    z3::expr loop;
    std::vector<z3::expr> advances;  // advances[i]: some position in i..K advances (exactly)
  };
  // "Reaching cell j with these requirements failed": a[k][t] is forced when the destuttered
  // cells up to position k can be split into t+1 consecutive non-empty groups, every cell of
  // group i with a required set containing req[i] (req holds no two equal neighbours but
  // possibly the last two).
  struct PrefixBlock {
    z3::expr guard;  // true for a hard block; a soft block's literal, assumed while in force
    std::vector<std::vector<int>> req;  // subformula indices, t = 0..j
    std::vector<std::vector<z3::expr>> a;
  };
  // An exact lasso (canonical): e[k][t] is forced when the destuttered cells up to position k
  // are exactly d_0.. of the lasso's infinite sequence, the current one being d_t.
  struct ExactBlock {
    z3::expr guard;  // as PrefixBlock::guard
    std::vector<std::vector<char>> cells;  // membership per subformula index
    std::optional<int> loop;
    bool vacuous = false;  // d_0 differs from the initial label: blocks nothing
    std::vector<std::vector<z3::expr>> e;
  };

  const Problem& problem;
  const Formula& formula;
  Options options;
  // The planner's (DiscretePlanner::Impl), which owns this object and outlives it.
  const std::vector<int>& subformulas;
  const std::vector<int>& sf_index;  // node -> index in subformulas, or -1
  const std::vector<char>& initial_bits;  // per subformula: holds at the initial belief
  std::vector<int> temporal;  // reachable non-propositional nodes, children first
  std::vector<int> temporal_index;
  std::vector<char> sink;  // truth of every node on the all-literals-false sink

  // One fresh context per planner. Reusing contexts across planners would save about 1.7 ms
  // a planner (creating a Z3 4.8 context, which initializes some 17 MB of tables, ~0.55 ms;
  // deleting it with its solver ~1.2 ms), but Z3 recycles expression ids, so a reused context
  // changes the order of its search and with it the paths proposed: the same problem and seed
  // would give different plans depending on what the process solved before (measured: 40 of
  // 63 listings differed).
  z3::context ctx;
  internal::Z3InterruptGuard interrupt;  // Options::stop (after ctx)
  z3::solver solver;
  int fresh_counter = 0;
  std::vector<z3::expr> A, B, H, c, m0, lower, upper;  // exact data (row-major matrices)
  std::vector<char> has_lower, has_upper;
  std::vector<z3::expr> atom_offset;               // a
  std::vector<std::vector<z3::expr>> atom_normal;  // h (zeros as 0)
  std::vector<Position> positions;
  std::vector<std::vector<z3::expr>> fvars;  // [k][temporal index]
  std::map<int, Bound> bounds;
  std::vector<PrefixBlock> prefix_blocks;
  std::vector<ExactBlock> exact_blocks;
  std::map<int, z3::expr> soft_guards;  // handle -> guard of the soft blocks in force
  int current_bound = -1;
  int largest_unsat_bound = -1;  // no path up to this bound (blocks only remove paths)

  // `o` is valid (DiscretePlanner checked it); the vectors are the planner's, computed once.
  Z3Planner(const Problem& p, const Options& o, const std::vector<int>& state_subformulas,
            const std::vector<int>& subformula_index, const std::vector<char>& initial);

  // The solver is Z3's incremental SMT core itself ("simple"): every check has assumptions,
  // so the default combined solver would use that core anyway, after a set-up on the first
  // assertion that costs about 3 ms here, more than a whole first check of a small problem.
  // The old simplex (arith.solver 2) without relevancy filtering is about 2.5x faster than
  // Z3 4.8.12's defaults on these unrollings (many strict bounds, Boolean-heavy search).
  void SetSolverParams(unsigned timeout_ms);

  z3::expr Fresh(const char* prefix) {
    return ctx.bool_const((std::string(prefix) + "!" + std::to_string(fresh_counter++)).c_str());
  }
  z3::expr FreshReal(const char* prefix) {
    return ctx.real_const((std::string(prefix) + "!" + std::to_string(fresh_counter++)).c_str());
  }
  z3::expr And(const std::vector<z3::expr>& xs) {
    z3::expr_vector v(ctx);
    for (const auto& x : xs) v.push_back(x);
    return xs.empty() ? ctx.bool_val(true) : z3::mk_and(v);
  }
  bool IsConstant(int s) const {
    const NodeKind kind = formula.node(subformulas[s]).kind;
    return kind == NodeKind::kTrue || kind == NodeKind::kFalse;
  }

  // Truth of a propositional node at the point x (zero covariance, strict atoms).
  z3::expr AtPoint(int node, const std::vector<z3::expr>& x, std::map<int, z3::expr>* memo);

  // The mean label of x is exactly `label` (x is in the region R(label)).
  z3::expr LabelIs(const std::vector<z3::expr>& label, const std::vector<z3::expr>& x);
  z3::expr InBounds(const std::vector<z3::expr>& x);

  void EnsureFormulaVars(int k) {
    while (static_cast<int>(fvars.size()) <= k) {
      std::vector<z3::expr> v;
      for (size_t i = 0; i < temporal.size(); ++i) v.push_back(Fresh("f"));
      fvars.push_back(std::move(v));
    }
  }
  z3::expr Value(int node, int k) {
    const int s = sf_index[node];
    if (s >= 0) return positions[k].req[s];
    return fvars[k][temporal_index[node]];
  }

  z3::expr ReqContains(int k, const std::vector<int>& req);
  z3::expr CellEquals(int k, const std::vector<char>& cell);
  z3::expr SameState(int i, int k);

  // The unrolling (z3_unrolling.cc): position k with its transition from k-1, and bound K's
  // (K,L)-loop constraints behind its activation literal.
  void AddPosition();
  void AddTransition(int k);
  void AddBound(int K);

  // The blocks' monitors (z3_blocks.cc), extended with each new position and bound.
  void ExtendPrefixBlock(PrefixBlock* b, int k);
  void ExtendExactBlock(ExactBlock* b, int k);
  void AddExactBoundConstraint(const ExactBlock& b, int K);

  // Membership per subformula index. Cells of a counterexample are state subformulas
  // (DiscretePlanner::Impl::Validate checked them).
  std::vector<char> Bits(const std::vector<int>& cell) const {
    std::vector<char> bits(subformulas.size(), 0);
    for (int node : cell) bits[sf_index[node]] = 1;
    return bits;
  }

  // `cx` has passed DiscretePlanner::Impl::Validate. handle >= 0: a soft block (its
  // constraints hold under a guard literal, assumed by every check until Release(handle)).
  void Block(const Counterexample& cx, int handle = -1);

  AbstractPath Extract(const z3::model& model, int K);

  // Options::shortest: the smallest bound b in (largest_unsat_bound, K] with a path, by
  // bisection on the number of stutters forced in front (K - b of them make the unrolling of
  // bound K one of bound b). Keeps the best model; a check that does not answer sat or unsat
  // (time budget) ends the search with what was found.
  int Shorten(int K, Clock::time_point t0, z3::model* model, Statistics* st);

  int NextBound(int K) const {
    const int grown = static_cast<int>(std::ceil(K * options.growth - 1e-9));
    return std::min(options.max_bound, std::max(K + 1, grown));
  }

  // One call; the time budget counts from t0.
  Result Next(Clock::time_point t0);

  void Release(int handle) {
    if (soft_guards.erase(handle)) largest_unsat_bound = -1;  // released paths may be shorter
  }

  // The following Next() calls look for paths from this bound on (bounds only grow).
  void StartAt(int bound) {
    current_bound = std::max(current_bound < 0 ? options.initial_bound : current_bound, bound);
  }
};

}  // namespace internal
}  // namespace idprtl
