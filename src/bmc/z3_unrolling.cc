// The discrete planner's Z3 unrolling (z3_planner.h has the encoding): the exact data, the
// positions with their labels, required sets, stutters and transitions, the formula's linear
// unrolling, and per bound K the (K,L)-loop encoding behind its activation literal.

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

Z3Planner::Z3Planner(const Problem& p, const Options& o, const std::vector<int>& state_subformulas,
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

void Z3Planner::SetSolverParams(unsigned timeout_ms) {
  z3::params params(ctx);
  params.set("arith.solver", 2u);
  params.set("relevancy", 0u);
  params.set("timeout", timeout_ms);
  internal::NoZ3CtrlC(&params);  // Ctrl-C is the program's (Options::stop)
  solver.set(params);
}

z3::expr Z3Planner::AtPoint(int node, const std::vector<z3::expr>& x, std::map<int, z3::expr>* memo) {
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

z3::expr Z3Planner::LabelIs(const std::vector<z3::expr>& label, const std::vector<z3::expr>& x) {
  std::map<int, z3::expr> memo;
  std::vector<z3::expr> parts;
  for (size_t s = 0; s < subformulas.size(); ++s)
    if (!IsConstant(static_cast<int>(s)))
      parts.push_back(label[s] == AtPoint(subformulas[s], x, &memo));
  return And(parts);
}

z3::expr Z3Planner::InBounds(const std::vector<z3::expr>& x) {
  std::vector<z3::expr> parts;
  for (size_t i = 0; i < x.size(); ++i) {
    if (has_lower[i]) parts.push_back(x[i] >= lower[i]);
    if (has_upper[i]) parts.push_back(x[i] <= upper[i]);
  }
  return And(parts);
}

z3::expr Z3Planner::ReqContains(int k, const std::vector<int>& req) {
  std::vector<z3::expr> parts;
  for (int s : req) parts.push_back(positions[k].req[s]);
  return And(parts);
}

z3::expr Z3Planner::CellEquals(int k, const std::vector<char>& cell) {
  std::vector<z3::expr> parts;
  for (size_t s = 0; s < subformulas.size(); ++s)
    parts.push_back(cell[s] ? positions[k].label[s] : !positions[k].label[s]);
  return And(parts).simplify();
}

z3::expr Z3Planner::SameState(int i, int k) {
  std::vector<z3::expr> parts;
  for (size_t s = 0; s < subformulas.size(); ++s) {
    if (IsConstant(static_cast<int>(s))) continue;
    parts.push_back(positions[i].label[s] == positions[k].label[s]);
    parts.push_back(positions[i].req[s] == positions[k].req[s]);
  }
  return And(parts);
}

void Z3Planner::AddPosition() {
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

void Z3Planner::AddTransition(int k) {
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

void Z3Planner::AddBound(int K) {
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

}  // namespace internal
}  // namespace idprtl
