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

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "abstraction/exact_real.h"
#include "bmc/explicit_first_path.h"
#include "common/z3_interrupt.h"
#include "idprtl/belief.h"
#include "idprtl/bmc.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A lasso of cells in canonical form: merged repeats from position 1 on (across the
// wrap-around too), the loop's minimal period and the shortest prefix. Two lassos denote
// the same infinite destuttered sequence iff their canonical forms are equal.
template <class T>
struct Lasso {
  std::vector<T> cells;
  std::optional<int> loop;
};

template <class T>
std::vector<T> DestutterFromOne(const std::vector<T>& in) {
  std::vector<T> out;
  for (size_t i = 0; i < in.size(); ++i) {
    if (i >= 2 && in[i] == out.back()) continue;
    out.push_back(in[i]);
  }
  return out;
}

template <class T>
Lasso<T> Canonical(const std::vector<T>& cells, std::optional<int> loop) {
  if (!loop) return {DestutterFromOne(cells), std::nullopt};
  std::vector<T> p = DestutterFromOne(std::vector<T>(cells.begin(), cells.begin() + *loop));
  std::vector<T> q;
  for (size_t i = *loop; i < cells.size(); ++i)
    if (q.empty() || !(cells[i] == q.back())) q.push_back(cells[i]);
  while (q.size() > 1 && q.back() == q.front()) q.pop_back();
  if (p.size() >= 2 && p.back() == q.front()) p.pop_back();
  const size_t n = q.size();
  for (size_t period = 1; period < n; ++period) {
    if (n % period != 0) continue;
    bool periodic = true;
    for (size_t i = 0; i < n && periodic; ++i) periodic = q[i] == q[(i + period) % n];
    if (periodic) {
      q.resize(period);
      break;
    }
  }
  while (p.size() >= 2 && p.back() == q.back()) {
    p.pop_back();
    std::rotate(q.begin(), q.end() - 1, q.end());
  }
  Lasso<T> out;
  out.loop = static_cast<int>(p.size());
  out.cells = std::move(p);
  out.cells.insert(out.cells.end(), q.begin(), q.end());
  return out;
}

// A cell together with the required set chosen for it by the solver.
struct CellAndRequired {
  std::vector<int> label, required;
  bool operator==(const CellAndRequired&) const = default;
};

bool LeafHolds(const Formula& formula, int node, const std::vector<int>& set) {
  const NodeKind kind = formula.node(node).kind;
  if (kind == NodeKind::kTrue) return true;
  if (kind == NodeKind::kFalse) return false;
  return std::binary_search(set.begin(), set.end(), node);
}

bool HoldsOnSets(const Formula& formula, const std::vector<std::vector<int>>& sets,
                 std::optional<int> loop) {
  return HoldsOnLasso(formula, static_cast<int>(sets.size()), loop, LeafLevel::kStateSubformulas,
                      [&](int node, int k) { return LeafHolds(formula, node, sets[k]); });
}

}  // namespace

std::vector<std::vector<int>> MinimizeRequired(const Formula& formula,
                                               const std::vector<std::vector<int>>& start,
                                               std::optional<int> loop) {
  std::vector<std::vector<int>> sets = start;
  for (auto& set : sets) {
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
    std::erase_if(set, [&](int node) { return formula.node(node).kind == NodeKind::kTrue; });
  }
  if (sets.empty() || !HoldsOnSets(formula, sets, loop))
    throw std::invalid_argument("MinimizeRequired: the formula does not hold on the start sets");
  // Each removal is checked by recomputing only the nodes above the removed subformula (the
  // same answers as evaluating the whole lasso again, which made this cubic: 258 cells of 33
  // subformulas each, visiting 128 boxes around 32 obstacles, took 8 s).
  LeafRemovalEvaluation ev(formula, static_cast<int>(sets.size()), loop,
                           [&](int node, int k) { return LeafHolds(formula, node, sets[k]); });
  for (size_t k = 0; k < sets.size(); ++k) {
    std::vector<int>& set = sets[k];
    for (size_t i = 0; i < set.size();) {
      if (ev.TryRemove(set[i], static_cast<int>(k))) {
        set.erase(set.begin() + i);  // not needed here
        continue;
      }
      ++i;
    }
  }
  return sets;
}

bool DiscretePlanner::Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (max_bound < 0) return fail("max_bound: must be >= 0, got " + std::to_string(max_bound));
  if (initial_bound < 0 || initial_bound > max_bound)
    return fail("initial_bound: must be in [0, max_bound = " + std::to_string(max_bound) +
                "], got " + std::to_string(initial_bound));
  if (!(growth >= 1.0) || !std::isfinite(growth))
    return fail("growth: must be a finite number >= 1");
  if (std::isnan(time_budget_seconds)) return fail("time_budget_seconds: must not be NaN");
  return true;
}

namespace {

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
            const std::vector<int>& subformula_index, const std::vector<char>& initial)
      : problem(p),
        formula(p.formula),
        options(o),
        subformulas(state_subformulas),
        sf_index(subformula_index),
        initial_bits(initial),
        interrupt(ctx, o.stop),
        solver(ctx, z3::solver::simple()) {
    SetSolverParams(UINT_MAX);
    temporal_index.assign(formula.size(), -1);
    sink.assign(formula.size(), 0);
    for (int id : formula.Reachable()) {
      sink[id] = formula.HoldsWithAllLiteralsFalse(id);
      if (!formula.IsPropositional(id)) {
        temporal_index[id] = static_cast<int>(temporal.size());
        temporal.push_back(id);
      }
    }
    const LinearSystem& sys = problem.system;
    const int n = sys.n(), m = sys.m();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A.push_back(internal::ExactReal(ctx, sys.A(i, j)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) B.push_back(internal::ExactReal(ctx, sys.B(i, j)));
    const InputBounds& ib = problem.input_bounds;
    for (int i = 0; i < ib.H.rows(); ++i) {
      for (int j = 0; j < m; ++j) H.push_back(internal::ExactReal(ctx, ib.H(i, j)));
      c.push_back(internal::ExactReal(ctx, ib.c(i)));
    }
    for (int i = 0; i < n; ++i) {
      m0.push_back(internal::ExactReal(ctx, problem.initial.mean(i)));
      const double lo = problem.state_bounds.lower(i), hi = problem.state_bounds.upper(i);
      has_lower.push_back(std::isfinite(lo));
      has_upper.push_back(std::isfinite(hi));
      lower.push_back(internal::ExactReal(ctx, std::isfinite(lo) ? lo : 0.0));
      upper.push_back(internal::ExactReal(ctx, std::isfinite(hi) ? hi : 0.0));
    }
    for (const Atom& atom : problem.atoms) {
      atom_offset.push_back(internal::ExactReal(ctx, atom.a));
      std::vector<z3::expr> h;
      for (int i = 0; i < n; ++i) h.push_back(internal::ExactReal(ctx, atom.h(i)));
      atom_normal.push_back(std::move(h));
    }
  }

  // The solver is Z3's incremental SMT core itself ("simple"): every check has assumptions,
  // so the default combined solver would use that core anyway, after a set-up on the first
  // assertion that costs about 3 ms here, more than a whole first check of a small problem.
  // The old simplex (arith.solver 2) without relevancy filtering is about 2.5x faster than
  // Z3 4.8.12's defaults on these unrollings (many strict bounds, Boolean-heavy search).
  void SetSolverParams(unsigned timeout_ms) {
    z3::params params(ctx);
    params.set("arith.solver", 2u);
    params.set("relevancy", 0u);
    params.set("timeout", timeout_ms);
    internal::NoZ3CtrlC(&params);  // Ctrl-C is the program's (Options::stop)
    solver.set(params);
  }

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
  z3::expr AtPoint(int node, const std::vector<z3::expr>& x, std::map<int, z3::expr>* memo) {
    auto it = memo->find(node);
    if (it != memo->end()) return it->second;
    const FormulaNode& n = formula.node(node);
    z3::expr result = ctx.bool_val(true);
    switch (n.kind) {
      case NodeKind::kTrue:
        break;
      case NodeKind::kFalse:
        result = ctx.bool_val(false);
        break;
      case NodeKind::kLiteral: {
        const int a = n.literal.atom;
        z3::expr margin = atom_offset[a];  // a - h'x
        for (size_t i = 0; i < x.size(); ++i)
          if (problem.atoms[a].h(i) != 0.0) margin = margin - atom_normal[a][i] * x[i];
        result = n.literal.negated ? margin < 0 : margin > 0;
        break;
      }
      case NodeKind::kAnd:
        result = AtPoint(n.left, x, memo) && AtPoint(n.right, x, memo);
        break;
      case NodeKind::kOr:
        result = AtPoint(n.left, x, memo) || AtPoint(n.right, x, memo);
        break;
      default:
        throw std::logic_error("AtPoint: temporal node");
    }
    memo->emplace(node, result);
    return result;
  }

  // The mean label of x is exactly `label` (x is in the region R(label)).
  z3::expr LabelIs(const std::vector<z3::expr>& label, const std::vector<z3::expr>& x) {
    std::map<int, z3::expr> memo;
    std::vector<z3::expr> parts;
    for (size_t s = 0; s < subformulas.size(); ++s)
      if (!IsConstant(static_cast<int>(s)))
        parts.push_back(label[s] == AtPoint(subformulas[s], x, &memo));
    return And(parts);
  }
  z3::expr InBounds(const std::vector<z3::expr>& x) {
    std::vector<z3::expr> parts;
    for (size_t i = 0; i < x.size(); ++i) {
      if (has_lower[i]) parts.push_back(x[i] >= lower[i]);
      if (has_upper[i]) parts.push_back(x[i] <= upper[i]);
    }
    return And(parts);
  }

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

  z3::expr ReqContains(int k, const std::vector<int>& req) {
    std::vector<z3::expr> parts;
    for (int s : req) parts.push_back(positions[k].req[s]);
    return And(parts);
  }
  z3::expr CellEquals(int k, const std::vector<char>& cell) {
    std::vector<z3::expr> parts;
    for (size_t s = 0; s < subformulas.size(); ++s)
      parts.push_back(cell[s] ? positions[k].label[s] : !positions[k].label[s]);
    return And(parts).simplify();
  }
  z3::expr SameState(int i, int k) {
    std::vector<z3::expr> parts;
    for (size_t s = 0; s < subformulas.size(); ++s) {
      if (IsConstant(static_cast<int>(s))) continue;
      parts.push_back(positions[i].label[s] == positions[k].label[s]);
      parts.push_back(positions[i].req[s] == positions[k].req[s]);
    }
    return And(parts);
  }

  void AddPosition() {
    const int k = static_cast<int>(positions.size());
    EnsureFormulaVars(k + 1);
    Position p(ctx);
    for (size_t s = 0; s < subformulas.size(); ++s) {
      const NodeKind kind = formula.node(subformulas[s]).kind;
      if (kind == NodeKind::kTrue || kind == NodeKind::kFalse) {
        p.label.push_back(ctx.bool_val(kind == NodeKind::kTrue));
        p.req.push_back(ctx.bool_val(kind == NodeKind::kTrue));
        continue;
      }
      if (k == 0) {
        p.label.push_back(ctx.bool_val(initial_bits[s] != 0));
        p.req.push_back(initial_bits[s] ? Fresh("r") : ctx.bool_val(false));
      } else {
        p.label.push_back(Fresh("l"));
        p.req.push_back(Fresh("r"));
        solver.add(z3::implies(p.req.back(), p.label.back()));
      }
    }
    if (k >= 1) {
      p.st = Fresh("st");
      p.init = Fresh("init");
      p.adv = Fresh("adv");
    }
    positions.push_back(p);
    if (k >= 1) AddTransition(k);
    for (int id : temporal) {
      const FormulaNode& n = formula.node(id);
      const z3::expr v = fvars[k][temporal_index[id]];
      z3::expr def = ctx.bool_val(true);
      switch (n.kind) {
        case NodeKind::kAnd:
          def = Value(n.left, k) && Value(n.right, k);
          break;
        case NodeKind::kOr:
          def = Value(n.left, k) || Value(n.right, k);
          break;
        case NodeKind::kUntil:
          def = Value(n.right, k) || (Value(n.left, k) && fvars[k + 1][temporal_index[id]]);
          break;
        case NodeKind::kRelease:
          def = Value(n.right, k) && (Value(n.left, k) || fvars[k + 1][temporal_index[id]]);
          break;
        default:
          throw std::logic_error("temporal node of a propositional kind");
      }
      solver.add(z3::implies(v, def));
    }
    if (k == 0) solver.add(Value(formula.root(), 0));
    for (PrefixBlock& b : prefix_blocks) ExtendPrefixBlock(&b, k);
    for (ExactBlock& b : exact_blocks) ExtendExactBlock(&b, k);
  }

  void AddTransition(int k) {
    const Position& q = positions[k - 1];
    const Position& p = positions[k];
    std::vector<z3::expr> same;
    for (size_t s = 0; s < subformulas.size(); ++s)
      if (!IsConstant(static_cast<int>(s))) same.push_back(p.label[s] == q.label[s]);
    const z3::expr eq = And(same);
    solver.add(p.init == (q.init && p.st));
    solver.add(p.adv == z3::ite(q.init, !p.st, !eq));
    solver.add(z3::implies(p.st, eq));
    // Symmetry breaking: stutters only right after position 0 (padding in front keeps every
    // path of a smaller bound), and a cell repeated by a real step only where a one-cell loop
    // closes, at the last position (AddBound). Without this, an unsatisfiable bound has to be
    // refuted for every placement of the padding.
    solver.add(z3::implies(p.st, q.init));
    positions[k].self_loop = !p.st && !q.init && eq;
    // Required sets are constant along a destuttered block (a union would do as well).
    for (size_t s = 0; s < subformulas.size(); ++s)
      if (!IsConstant(static_cast<int>(s))) solver.add(z3::implies(!p.adv, p.req[s] == q.req[s]));

    const int n = problem.system.n(), m = problem.system.m();
    std::vector<z3::expr> z, u, y;
    for (int i = 0; i < n; ++i) z.push_back(FreshReal("z"));
    for (int j = 0; j < m; ++j) u.push_back(FreshReal("u"));
    for (int i = 0; i < n; ++i) y.push_back(FreshReal("y"));
    for (int i = 0; i < n; ++i) {
      z3::expr next = ctx.real_val(0);
      for (int j = 0; j < n; ++j)
        if (problem.system.A(i, j) != 0.0) next = next + A[i * n + j] * z[j];
      for (int j = 0; j < m; ++j)
        if (problem.system.B(i, j) != 0.0) next = next + B[i * m + j] * u[j];
      solver.add(y[i] == next);
    }
    std::vector<z3::expr> at_m0;
    for (int i = 0; i < n; ++i) at_m0.push_back(z[i] == m0[i]);
    std::vector<z3::expr> admissible;
    for (size_t r = 0; r < c.size(); ++r) {
      z3::expr hu = ctx.real_val(0);
      for (int j = 0; j < m; ++j)
        if (problem.input_bounds.H(r, j) != 0.0) hu = hu + H[r * m + j] * u[j];
      admissible.push_back(hu <= c[r]);
    }
    solver.add(z3::implies(!p.st && q.init, And(at_m0)));
    solver.add(z3::implies(!p.st && !q.init, InBounds(z) && LabelIs(q.label, z)));
    solver.add(z3::implies(!p.st, And(admissible) && InBounds(y) && LabelIs(p.label, y)));
  }

  void AddBound(int K) {
    while (static_cast<int>(positions.size()) <= K) AddPosition();
    Bound b{Fresh("act"), {}, ctx.bool_val(false), {}};
    const z3::expr& act = b.act;
    std::vector<z3::expr> inloop{ctx.bool_val(false)};
    b.select.push_back(ctx.bool_val(false));  // index 0 unused
    for (int i = 1; i <= K; ++i) {
      b.select.push_back(Fresh("sel"));
      inloop.push_back(Fresh("inloop"));
      solver.add(z3::implies(act, inloop[i] == (inloop[i - 1] || b.select[i])));
      solver.add(z3::implies(act, z3::implies(b.select[i], !inloop[i - 1])));
    }
    b.loop = inloop[K];
    // ns[i]: some position in i..K is a real transition (a loop made of stutters alone would
    // invent a self loop that no step witnesses).
    std::vector<z3::expr> ns(K + 2, ctx.bool_val(false));
    for (int i = K; i >= 1; --i) {
      ns[i] = Fresh("ns");
      solver.add(z3::implies(act, z3::implies(ns[i], !positions[i].st || ns[i + 1])));
    }
    for (int k = 1; k < K; ++k) solver.add(z3::implies(act, !positions[k].self_loop));
    b.advances.assign(K + 2, ctx.bool_val(false));
    for (int i = K; i >= 1; --i) {
      b.advances[i] = Fresh("as");
      solver.add(z3::implies(act, b.advances[i] == (positions[i].adv || b.advances[i + 1])));
    }
    for (int i = 1; i <= K; ++i) {
      if (i == 1) {  // position 0 is the initial state, never the state before a loop start
        solver.add(z3::implies(act, !b.select[1]));
        continue;
      }
      solver.add(z3::implies(
          act, z3::implies(b.select[i], SameState(i - 1, K) && !positions[i - 1].init && ns[i])));
    }
    // Position K+1, the successor of K: the loop start, or the all-literals-false sink.
    for (int id : temporal) {
      const FormulaNode& n = formula.node(id);
      if (n.kind != NodeKind::kUntil && n.kind != NodeKind::kRelease) continue;
      const int ti = temporal_index[id];
      const z3::expr next = fvars[K + 1][ti];
      if (!sink[id]) solver.add(z3::implies(act && !b.loop, !next));
      for (int i = 2; i <= K; ++i)
        solver.add(z3::implies(act && b.select[i] && next, fvars[i][ti]));
      if (n.kind == NodeKind::kUntil) {  // the eventuality is fulfilled inside the loop
        z3::expr previous = ctx.bool_val(false);
        for (int i = 1; i <= K; ++i) {
          z3::expr ev = Fresh("ev");
          solver.add(
              z3::implies(act, z3::implies(ev, previous || (inloop[i] && Value(n.right, i)))));
          previous = ev;
        }
        solver.add(z3::implies(act && b.loop && next, previous));
      }
    }
    bounds.emplace(K, b);
    for (const ExactBlock& e : exact_blocks) AddExactBoundConstraint(e, K);
  }

  void ExtendPrefixBlock(PrefixBlock* b, int k) {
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

  void ExtendExactBlock(ExactBlock* b, int k) {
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

  void AddExactBoundConstraint(const ExactBlock& b, int K) {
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

  // Membership per subformula index. Cells of a counterexample are state subformulas
  // (DiscretePlanner::Impl::Validate checked them).
  std::vector<char> Bits(const std::vector<int>& cell) const {
    std::vector<char> bits(subformulas.size(), 0);
    for (int node : cell) bits[sf_index[node]] = 1;
    return bits;
  }

  // `cx` has passed DiscretePlanner::Impl::Validate. handle >= 0: a soft block (its
  // constraints hold under a guard literal, assumed by every check until Release(handle)).
  void Block(const Counterexample& cx, int handle = -1) {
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

  AbstractPath Extract(const z3::model& model, int K) {
    auto holds = [&](const z3::expr& e) { return model.eval(e, true).is_true(); };
    const Bound& bound = bounds.at(K);
    std::optional<int> select;
    for (int i = 1; i <= K; ++i)
      if (holds(bound.select[i])) select = i;
    const int last = select ? K - 1 : K;  // with a loop, position K repeats position L-1
    std::vector<CellAndRequired> items;
    std::optional<int> loop;
    for (int k = 0; k <= last; ++k) {
      if (k >= 1 && holds(positions[k].init)) continue;  // a stutter of the initial state
      if (select && k == *select - 1) loop = static_cast<int>(items.size());
      CellAndRequired item;
      for (size_t s = 0; s < subformulas.size(); ++s) {
        if (holds(positions[k].label[s])) item.label.push_back(subformulas[s]);
        if (!IsConstant(static_cast<int>(s)) && holds(positions[k].req[s]))
          item.required.push_back(subformulas[s]);
      }
      items.push_back(std::move(item));
    }
    Lasso<CellAndRequired> canonical = Canonical(items, loop);
    AbstractPath path;
    path.loop = canonical.loop;
    path.bound = K;
    for (auto& item : canonical.cells) {
      path.labels.push_back(std::move(item.label));
      path.required.push_back(std::move(item.required));
    }
    if (!HoldsOnSets(formula, path.required, path.loop))
      throw std::logic_error(
          "DiscretePlanner: internal error: the solver's required sets do not "
          "satisfy the formula");
    if (options.minimize) path.required = MinimizeRequired(formula, path.required, path.loop);
    return path;
  }

  // Options::shortest: the smallest bound b in (largest_unsat_bound, K] with a path, by
  // bisection on the number of stutters forced in front (K - b of them make the unrolling of
  // bound K one of bound b). Keeps the best model; a check that does not answer sat or unsat
  // (time budget) ends the search with what was found.
  int Shorten(int K, Clock::time_point t0, z3::model* model, Statistics* st) {
    int lo = largest_unsat_bound + 1, hi = K;
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      unsigned timeout_ms = UINT_MAX;
      if (options.time_budget_seconds > 0) {
        const double left = options.time_budget_seconds - SecondsSince(t0);
        if (left <= 0) break;
        timeout_ms = static_cast<unsigned>(std::min(left * 1000.0 + 1.0, 4.0e9));
      }
      SetSolverParams(timeout_ms);
      z3::expr_vector assumptions(ctx);
      assumptions.push_back(bounds.at(K).act);
      for (int k = 1; k <= K - mid; ++k) assumptions.push_back(positions[k].st);
      for (const auto& entry : soft_guards) assumptions.push_back(entry.second);
      const auto tc = Clock::now();
      const z3::check_result answer = solver.check(assumptions);
      st->z3_seconds += SecondsSince(tc);
      ++st->checks;
      if (answer == z3::sat) {
        hi = mid;
        *model = solver.get_model();
      } else if (answer == z3::unsat) {
        lo = mid + 1;
        largest_unsat_bound = std::max(largest_unsat_bound, mid);
      } else {
        break;
      }
    }
    return hi;
  }

  int NextBound(int K) const {
    const int grown = static_cast<int>(std::ceil(K * options.growth - 1e-9));
    return std::min(options.max_bound, std::max(K + 1, grown));
  }

  // One call; the time budget counts from t0.
  Result Next(Clock::time_point t0) {
    Result result;
    Statistics& st = result.statistics;
    auto finish = [&]() {
      st.total_seconds = SecondsSince(t0);
      return result;
    };
    try {
      if (current_bound < 0) current_bound = options.initial_bound;
      while (true) {
        const int K = current_bound;
        st.bound = K;
        if (StopRaised(options.stop)) {
          result.status = Status::kUnknown;
          result.bound = K;
          result.message = "interrupted";
          return finish();
        }
        if (!bounds.count(K)) {
          const auto te = Clock::now();
          AddBound(K);
          st.encoding_seconds += SecondsSince(te);
          st.z3_seconds += SecondsSince(te);
        }
        unsigned timeout_ms = UINT_MAX;
        if (options.time_budget_seconds > 0) {
          const double left = options.time_budget_seconds - SecondsSince(t0);
          if (left <= 0) {
            result.status = Status::kUnknown;
            result.bound = K;
            result.message = "time budget of " + std::to_string(options.time_budget_seconds) +
                             " s exhausted at bound " + std::to_string(K);
            return finish();
          }
          timeout_ms = static_cast<unsigned>(std::min(left * 1000.0 + 1.0, 4.0e9));
        }
        SetSolverParams(timeout_ms);
        z3::expr_vector assumptions(ctx);
        assumptions.push_back(bounds.at(K).act);
        for (const auto& entry : soft_guards) assumptions.push_back(entry.second);
        const auto tc = Clock::now();
        const z3::check_result answer = solver.check(assumptions);
        st.z3_seconds += SecondsSince(tc);
        ++st.checks;
        if (answer == z3::sat) {
          z3::model model = solver.get_model();
          int found_bound = K;
          if (options.shortest) found_bound = Shorten(K, t0, &model, &st);
          result.path = Extract(model, K);
          result.path->bound = found_bound;
          result.status = Status::kPath;
          result.bound = found_bound;
          result.message = "path of " + std::to_string(result.path->size()) + " cells at bound " +
                           std::to_string(K);
          return finish();
        }
        if (answer == z3::unknown) {
          result.status = Status::kUnknown;
          result.bound = K;
          result.message = StopRaised(options.stop)
                               ? "interrupted"
                               : "z3: " + solver.reason_unknown() + " at bound " + std::to_string(K);
          return finish();
        }
        const z3::expr_vector core = solver.unsat_core();
        if (core.empty()) {
          result.status = Status::kExhausted;
          result.bound = options.max_bound;
          result.no_path_at_any_bound = true;
          result.message =
              "no path at any bound: the bound-independent constraints are "
              "unsatisfiable";
          return finish();
        }
        // Which assumptions the core holds: the bound's literal, soft guards.
        bool bound_in_core = false, soft_in_core = false;
        for (unsigned i = 0; i < core.size(); ++i) {
          if (z3::eq(core[i], bounds.at(K).act)) bound_in_core = true;
          else soft_in_core = true;  // (only the bound's literal and soft guards are assumed)
        }
        if (!bound_in_core) {
          // The soft blocks with the bound-independent constraints exclude every bound.
          result.status = Status::kExhausted;
          result.bound = options.max_bound;
          result.soft_blocks_involved = true;
          result.soft_blocks_at_any_bound = true;
          result.message = "no path at any bound that the soft blocks leave";
          return finish();
        }
        largest_unsat_bound = std::max(largest_unsat_bound, K);
        if (K >= options.max_bound) {
          result.status = Status::kExhausted;
          result.bound = K;
          result.soft_blocks_involved = soft_in_core;
          result.message = "no path up to bound " + std::to_string(K);
          return finish();
        }
        current_bound = NextBound(K);
      }
    } catch (const z3::exception& e) {
      result.status = Status::kUnknown;
      result.path.reset();
      result.message = StopRaised(options.stop) ? "interrupted" : std::string("z3 error: ") + e.msg();
      return finish();
    }
  }

  void Release(int handle) {
    if (soft_guards.erase(handle)) largest_unsat_bound = -1;  // released paths may be shorter
  }

  // The following Next() calls look for paths from this bound on (bounds only grow).
  void StartAt(int bound) {
    current_bound = std::max(current_bound < 0 ? options.initial_bound : current_bound, bound);
  }
};

}  // namespace

// The planner proper: answers the first Next() by the explicit search when it can
// (bmc/explicit_first_path.h) and creates the Z3 planner only when it is needed, replaying the
// blocks received until then.
struct DiscretePlanner::Impl {
  const Problem& problem;
  Options options;
  std::vector<int> subformulas;
  std::vector<int> sf_index;
  std::vector<char> initial_bits;
  std::vector<int> initial_label;
  std::unique_ptr<Z3Planner> z3;
  // Blocks received before Z3 was needed, with their soft handle (-1: hard).
  std::vector<std::pair<Counterexample, int>> pending;
  std::set<int> soft_in_force;
  int next_handle = 0;
  bool explicit_tried = false;
  int explicit_bound = -1;  // the bound of the explicit path, if one was returned
  std::string explicit_outcome;  // how the explicit search ended
  std::optional<Result> explicit_answer;  // repeated by Next() until the first Block()
  Statistics cumulative;

  Impl(const Problem& p, const Options& o) : problem(p), options(o) {
    std::string error;
    if (!options.IsValid(&error)) throw std::invalid_argument("DiscretePlanner::Options: " + error);
    const Formula& formula = problem.formula;
    subformulas = formula.StateSubformulas();
    sf_index.assign(formula.size(), -1);
    for (size_t i = 0; i < subformulas.size(); ++i) sf_index[subformulas[i]] = static_cast<int>(i);
    for (int node : subformulas) {
      const NodeKind kind = formula.node(node).kind;
      const bool holds = kind == NodeKind::kTrue ||
                         (kind != NodeKind::kFalse && HoldsAtBelief(problem, node, problem.initial));
      initial_bits.push_back(holds);
      if (holds) initial_label.push_back(node);
    }
  }

  Z3Planner& EnsureZ3() {
    if (z3) return *z3;
    try {
      z3 = std::make_unique<Z3Planner>(problem, options, subformulas, sf_index, initial_bits);
      if (explicit_bound >= 0) z3->StartAt(explicit_bound);
      for (const auto& [cx, handle] : pending) z3->Block(cx, handle);
      pending.clear();
    } catch (const z3::exception& e) {
      z3.reset();
      throw std::runtime_error(std::string("DiscretePlanner: z3 error: ") + e.msg());
    }
    return *z3;
  }

  // The one check of a counterexample, when it is given (Z3 may be created only later).
  void Validate(const Counterexample& cx) const {
    const AbstractPath& path = cx.path;
    auto check_cell = [&](const std::vector<int>& cell, const char* what) {
      for (int node : cell)
        if (node < 0 || node >= problem.formula.size() || sf_index[node] < 0)
          throw std::invalid_argument(std::string("DiscretePlanner::Block: ") + what + ": node " +
                                      std::to_string(node) + " is not a state subformula");
    };
    if (cx.kind == Counterexample::Kind::kPrefix) {
      const int j = cx.failed_cell;
      if (j < 0 || j >= path.size())
        throw std::invalid_argument("DiscretePlanner::Block: failed_cell " + std::to_string(j) +
                                    " is not a cell of the path (" + std::to_string(path.size()) +
                                    " cells)");
      for (int t = 0; t <= j; ++t) check_cell(path.required[t], "required");
      return;
    }
    if (path.labels.empty()) throw std::invalid_argument("DiscretePlanner::Block: empty path");
    if (path.loop && (*path.loop < 1 || *path.loop >= static_cast<int>(path.labels.size())))
      throw std::invalid_argument("DiscretePlanner::Block: loop start " +
                                  std::to_string(*path.loop) + " out of range [1, " +
                                  std::to_string(path.labels.size() - 1) + "]");
    for (const auto& label : path.labels) check_cell(label, "labels");
  }

  void Block(const Counterexample& cx, int handle = -1) {
    Validate(cx);
    explicit_answer.reset();
    if (handle >= 0) soft_in_force.insert(handle);
    if (z3) {
      try {
        z3->Block(cx, handle);
      } catch (const z3::exception& e) {
        throw std::runtime_error(std::string("DiscretePlanner::Block: z3 error: ") + e.msg());
      }
    } else {
      pending.emplace_back(cx, handle);
    }
  }

  void Release(int handle) {
    if (!soft_in_force.erase(handle)) return;
    if (z3) {
      z3->Release(handle);
      return;
    }
    for (auto it = pending.begin(); it != pending.end(); ++it)
      if (it->second == handle) {
        pending.erase(it);
        break;
      }
  }

  void RaiseMaxBound(int bound) {
    if (bound <= options.max_bound) return;
    options.max_bound = bound;
    if (z3) z3->options.max_bound = bound;
  }

  // The explicit search's path as a Result, or nullopt.
  std::optional<Result> ExplicitFirst() {
    const auto t0 = Clock::now();
    const internal::ExplicitPathSearch search = internal::FindExplicitFirstPath(
        problem, subformulas, initial_bits, options.max_bound, internal::ExplicitPathLimits());
    explicit_outcome = search.outcome + " after " + std::to_string(search.lps) + " LPs";
    if (!search.path) return std::nullopt;
    const Formula& formula = problem.formula;
    Lasso<std::vector<int>> canonical = Canonical(search.path->labels, search.path->loop);
    AbstractPath path;
    path.labels = std::move(canonical.cells);
    path.loop = canonical.loop;
    const int cells = static_cast<int>(path.labels.size());
    const int natural = path.loop ? cells : cells - 1;
    if (natural > options.max_bound) {
      explicit_outcome = "a path at bound " + std::to_string(natural) + ", above max_bound " +
                         std::to_string(options.max_bound);
      return std::nullopt;
    }
    path.bound = options.shortest ? natural : std::max(natural, options.initial_bound);
    if (!HoldsOnSets(formula, path.labels, path.loop))
      throw std::logic_error("DiscretePlanner: internal error: the explicit path does not satisfy "
                             "the formula");
    if (options.minimize) {
      path.required = MinimizeRequired(formula, path.labels, path.loop);
    } else {
      for (const auto& label : path.labels) {
        std::vector<int> req;
        for (int node : label)
          if (formula.node(node).kind != NodeKind::kTrue) req.push_back(node);
        path.required.push_back(std::move(req));
      }
    }
    Result result;
    result.status = Status::kPath;
    result.bound = path.bound;
    result.message = "path of " + std::to_string(path.size()) + " cells at bound " +
                     std::to_string(path.bound) + " (explicit search, " +
                     std::to_string(search.lps) + " LPs)";
    result.path = std::move(path);
    result.statistics.bound = result.bound;
    result.statistics.explicit_seconds = SecondsSince(t0);
    return result;
  }

  Result Next() {
    const auto t0 = Clock::now();
    Result result;
    std::string explicit_note;
    if (!z3 && pending.empty() && options.explicit_first_path) {
      if (!explicit_tried) {
        explicit_tried = true;
        std::optional<Result> found = ExplicitFirst();
        if (found) {
          explicit_bound = found->bound;
          explicit_answer = std::move(found);
          Statistics& st = explicit_answer->statistics;
          st.total_seconds = SecondsSince(t0);
          Add(st);
          return *explicit_answer;
        }
        result.statistics.explicit_seconds = SecondsSince(t0);
        explicit_note = " (explicit search: " + explicit_outcome + ")";
      }
      if (explicit_answer) {
        result = *explicit_answer;
        result.statistics = Statistics();
        result.statistics.bound = result.bound;
        result.statistics.total_seconds = SecondsSince(t0);
        Add(result.statistics);
        return result;
      }
    }
    const double explicit_seconds = result.statistics.explicit_seconds;
    try {
      // The budget counts from the start of this call, the explicit search included.
      Z3Planner& z3 = EnsureZ3();
      z3.options.time_budget_seconds = options.time_budget_seconds;
      result = z3.Next(t0);
    } catch (const std::runtime_error& e) {
      result = Result();
      result.status = Status::kUnknown;
      result.message = e.what();
    }
    result.message += explicit_note;
    result.statistics.explicit_seconds = explicit_seconds;
    result.statistics.total_seconds = SecondsSince(t0);
    Add(result.statistics);
    return result;
  }

  void Add(const Statistics& st) {
    cumulative.checks += st.checks;
    cumulative.z3_seconds += st.z3_seconds;
    cumulative.encoding_seconds += st.encoding_seconds;
    cumulative.explicit_seconds += st.explicit_seconds;
    cumulative.total_seconds += st.total_seconds;
    cumulative.bound = st.bound;
  }
};

DiscretePlanner::DiscretePlanner(const Problem& problem, const Options& options)
    : impl_(std::make_unique<Impl>(problem, options)) {}
DiscretePlanner::DiscretePlanner(const Problem& problem) : DiscretePlanner(problem, Options()) {}
DiscretePlanner::~DiscretePlanner() = default;

DiscretePlanner::Result DiscretePlanner::Next() { return impl_->Next(); }

void DiscretePlanner::Block(const Counterexample& counterexample) { impl_->Block(counterexample); }

int DiscretePlanner::BlockSoft(const Counterexample& counterexample) {
  const int handle = impl_->next_handle;
  impl_->Block(counterexample, handle);
  ++impl_->next_handle;
  return handle;
}

void DiscretePlanner::Release(int handle) { impl_->Release(handle); }

int DiscretePlanner::soft_blocks() const { return static_cast<int>(impl_->soft_in_force.size()); }

void DiscretePlanner::RaiseMaxBound(int bound) { impl_->RaiseMaxBound(bound); }

int DiscretePlanner::max_bound() const { return impl_->options.max_bound; }

void DiscretePlanner::set_time_budget(double seconds) {
  impl_->options.time_budget_seconds = std::isnan(seconds) ? 0.0 : seconds;
}

const std::vector<int>& DiscretePlanner::initial_label() const { return impl_->initial_label; }
const std::vector<int>& DiscretePlanner::state_subformulas() const { return impl_->subformulas; }
const DiscretePlanner::Statistics& DiscretePlanner::cumulative_statistics() const {
  return impl_->cumulative;
}

DiscretePlanner::Result ExplicitFirstPath(const Problem& problem, const DiscretePlanner::Options& options) {
  DiscretePlanner::Impl impl(problem, options);
  const auto t0 = Clock::now();
  std::optional<DiscretePlanner::Result> found = impl.ExplicitFirst();
  if (found) {
    found->statistics.total_seconds = SecondsSince(t0);
    return *found;
  }
  DiscretePlanner::Result r;
  r.status = DiscretePlanner::Status::kUnknown;
  r.message = "explicit search: " + impl.explicit_outcome;
  r.statistics.explicit_seconds = SecondsSince(t0);
  r.statistics.total_seconds = r.statistics.explicit_seconds;
  return r;
}

PathListing FirstPaths(const Problem& problem, int count, const DiscretePlanner::Options& options) {
  DiscretePlanner planner(problem, options);
  PathListing listing;
  for (int i = 0; i < count; ++i) {
    DiscretePlanner::Result r = planner.Next();
    if (!r.has_path()) {
      listing.end = std::move(r);
      break;
    }
    planner.Block(Counterexample::ExactLasso(*r.path));
    listing.paths.push_back(std::move(*r.path));
  }
  return listing;
}

namespace {
std::string Braced(const Problem& problem, const std::vector<int>& cell) {
  std::string out = "{";
  const std::vector<std::string> names = CellNames(problem, cell);
  for (size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out + "}";
}
}  // namespace

std::string FormatPaths(const Problem& problem, const PathListing& listing) {
  std::ostringstream out;
  for (size_t i = 0; i < listing.paths.size(); ++i) {
    const AbstractPath& p = listing.paths[i];
    out << "path " << i + 1 << ": bound " << p.bound << ", " << p.size()
        << (p.size() == 1 ? " cell" : " cells");
    if (p.loop)
      out << ", loop from cell " << *p.loop << "\n";
    else
      out << ", no loop\n";
    for (int k = 0; k < p.size(); ++k)
      out << "  cell " << k << ": label " << Braced(problem, p.labels[k]) << "; required "
          << Braced(problem, p.required[k]) << "\n";
  }
  if (listing.end) {
    if (listing.end->status == DiscretePlanner::Status::kExhausted)
      out << "no further path up to bound " << listing.end->bound << "\n";
    else
      out << "unknown after " << listing.paths.size() << " paths: " << listing.end->message << "\n";
  }
  return out.str();
}

}  // namespace idprtl
