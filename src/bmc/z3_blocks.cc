// The discrete planner's blocks in Z3: prefix blocks ("reaching cell j with these
// requirements failed") and exact-lasso blocks, as monitors extended with every new position
// and bound; hard, or soft behind a guard literal assumed by every check until released.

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
#include "bmc/z3_planner.h"
#include "bmc/lasso.h"
#include "common/z3_interrupt.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

void Z3Planner::ExtendPrefixBlock(PrefixBlock* b, int k) {
  const int j = static_cast<int>(b->req.size()) - 1;
  if (k == 0) {
    if (j == 0) {
      solver.add(z3::implies(b->guard, !ReqContains(0, b->req[0])));
      return;
    }
    z3::expr a0 = Fresh("pa");
    solver.add(z3::implies(ReqContains(0, b->req[0]), a0));
    std::vector<z3::expr> row{a0};
    for (int t = 1; t < j; ++t) row.push_back(ctx.bool_val(false));
    b->a.push_back(row);
    return;
  }
  if (j == 0) return;
  const Position& p = positions[k];
  const std::vector<z3::expr>& prev = b->a[k - 1];
  std::vector<z3::expr> row;
  for (int t = 0; t < j; ++t) {
    if (t > k) {
      row.push_back(ctx.bool_val(false));
      continue;
    }
    z3::expr a = Fresh("pa");
    solver.add(z3::implies(prev[t] && !p.adv, a));
    // A new cell that requires at least req[t] may stay in group t: synthesis merges
    // consecutive equal required sets before the search, so such a path gives the search
    // the problem it failed on, or a harder one, whatever the labels. (Exact equality
    // would not do: the required sets returned are minimized after Z3, so Z3's own may
    // be larger and would dodge the block.)
    solver.add(z3::implies(prev[t] && p.adv && ReqContains(k, b->req[t]), a));
    if (t >= 1) solver.add(z3::implies(prev[t - 1] && p.adv && ReqContains(k, b->req[t]), a));
    row.push_back(a);
  }
  solver.add(z3::implies(b->guard, !(prev[j - 1] && p.adv && ReqContains(k, b->req[j]))));
  b->a.push_back(row);
}

void Z3Planner::ExtendExactBlock(ExactBlock* b, int k) {
  if (b->vacuous) return;
  const int size = static_cast<int>(b->cells.size());
  if (k == 0) {
    std::vector<z3::expr> row{ctx.bool_val(true)};
    for (int t = 1; t < size; ++t) row.push_back(ctx.bool_val(false));
    b->e.push_back(row);
    return;
  }
  const Position& p = positions[k];
  const std::vector<z3::expr>& prev = b->e[k - 1];
  std::vector<z3::expr> row;
  for (int t = 0; t < size; ++t) row.push_back(t <= k ? Fresh("ea") : ctx.bool_val(false));
  for (int t = 0; t < size && t <= k; ++t) {
    if (t < k) solver.add(z3::implies(prev[t] && !p.adv, row[t]));
    int next = t + 1;
    if (next == size) {
      if (!b->loop) continue;
      next = *b->loop;
    }
    if (next > k) continue;
    solver.add(z3::implies(prev[t] && p.adv && CellEquals(k, b->cells[next]), row[next]));
  }
  b->e.push_back(row);
}

void Z3Planner::AddExactBoundConstraint(const ExactBlock& b, int K) {
  if (b.vacuous) return;
  const Bound& bound = bounds.at(K);
  const int size = static_cast<int>(b.cells.size());
  if (!b.loop) {
    solver.add(z3::implies(bound.act && b.guard, bound.loop || !b.e[K][size - 1]));
    return;
  }
  // The monitor is at the same index of the lasso at L-1 and at K, and (unless the lasso's
  // loop is a single cell) the encoding's loop L..K moves on at least once: then the
  // encoding repeats the lasso's loop forever. A loop of one block that stops at a cell of
  // a longer lasso loop is another lasso.
  const bool single_cell_loop = size - *b.loop == 1;
  for (int i = 2; i <= K; ++i)
    for (int t = *b.loop; t < size; ++t) {
      z3::expr same = bound.select[i] && b.e[i - 1][t] && b.e[K][t];
      if (!single_cell_loop) same = same && bound.advances[i];
      solver.add(z3::implies(bound.act && b.guard, !same));
    }
}

void Z3Planner::Block(const Counterexample& cx, int handle) {
  const AbstractPath& path = cx.path;
  z3::expr guard = ctx.bool_val(true);
  if (handle >= 0) {
    guard = Fresh("soft");
    soft_guards.emplace(handle, guard);
  }
  if (cx.kind == Counterexample::Kind::kPrefix) {
    const int j = cx.failed_cell;
    PrefixBlock b{guard, {}, {}};
    for (int t = 0; t <= j; ++t) {
      std::vector<char> bits = Bits(path.required[t]);
      std::vector<int> req;
      for (size_t s = 0; s < bits.size(); ++s)
        if (bits[s] && !IsConstant(static_cast<int>(s))) req.push_back(static_cast<int>(s));
      // A requirement of `false`, or (at cell 0) outside the initial label, is never met.
      for (size_t s = 0; s < bits.size(); ++s)
        if (bits[s] && formula.node(subformulas[s]).kind == NodeKind::kFalse) return;
      // Merge consecutive equal required sets, as synthesis merged them for the search
      // (the failed cell j keeps its own entry: reaching it is what failed).
      if (t > 0 && t < j && req == b.req.back()) continue;
      b.req.push_back(req);
    }
    prefix_blocks.push_back(std::move(b));
    PrefixBlock& added = prefix_blocks.back();
    for (int k = 0; k < static_cast<int>(positions.size()); ++k) ExtendPrefixBlock(&added, k);
    return;
  }
  std::vector<std::vector<char>> cells;
  for (const auto& label : path.labels) cells.push_back(Bits(label));
  Lasso<std::vector<char>> canonical = Canonical(cells, path.loop);
  ExactBlock b{guard, {}, {}, false, {}};
  b.cells = std::move(canonical.cells);
  b.loop = canonical.loop;
  b.vacuous = b.cells[0] != initial_bits;
  for (size_t s = 0; s < subformulas.size() && !b.vacuous; ++s)
    if (IsConstant(static_cast<int>(s)))
      for (const auto& cell : b.cells)
        if (cell[s] != (formula.node(subformulas[s]).kind == NodeKind::kTrue)) b.vacuous = true;
  exact_blocks.push_back(std::move(b));
  ExactBlock& added = exact_blocks.back();
  for (int k = 0; k < static_cast<int>(positions.size()); ++k) ExtendExactBlock(&added, k);
  for (const auto& [K, bound] : bounds)
    if (K >= current_bound) AddExactBoundConstraint(added, K);
}

}  // namespace internal
}  // namespace idprtl
