// Reachability of a propositional node's mean relaxation over an exact number of steps
// (deadline_proof.h, docs/time_bounds.md): one sparse LP per DNF term, states and inputs as
// columns, the dynamics as equality rows. An "unreachable" answer is the LPs' infeasibility,
// confirmed by a second solver (CLP, then GLPK): the two disagreeing gives kUnknown, never a
// verdict.

#include <cmath>
#include <map>

#include "idprtl/deadline_proof.h"
#include "idprtl/interrupt.h"
#include "trajopt/sparse_lp.h"

namespace idprtl {

using internal::SparseLp;
using internal::SparseLpSolver;
using internal::SparseLpStatus;

struct MeanReachability::Terms {
  std::map<int, std::pair<bool, std::vector<std::vector<Literal>>>> of;  // node -> (ok, terms)
};

MeanReachability::MeanReachability(const Problem& problem, const std::atomic<bool>* stop)
    : pb_(problem), stop_(stop), terms_(std::make_unique<Terms>()) {}

MeanReachability::~MeanReachability() = default;

namespace {

// The relaxed literal's bound: s h'm <= s a - q sd + margin (s = -1 for a negation).
double LiteralRhs(const Atom& atom, bool negated, double sd) {
  const double s = negated ? -1.0 : 1.0;
  const double qsd = atom.q * sd;
  return s * atom.a - qsd + 1e-7 * (1.0 + std::abs(atom.a) + qsd);
}

}  // namespace

MeanReachability::Answer MeanReachability::Reachable(const Eigen::VectorXd& from, int steps, int node) {
  return Reachable(from, steps, node, std::vector<double>(pb_.atoms.size(), 0.0));
}

MeanReachability::Answer MeanReachability::Reachable(const Eigen::VectorXd& from, int steps, int node,
                                                     const std::vector<double>& sd) {
  ThrowIfStopRaised(stop_);
  const Formula& f = pb_.formula;
  auto found = terms_->of.find(node);
  if (found == terms_->of.end()) {
    std::vector<std::vector<Literal>> terms;
    const bool ok = f.IsPropositional(node) && f.Dnf(node, 64, &terms);
    found = terms_->of.emplace(node, std::make_pair(ok, std::move(terms))).first;
  }
  if (!found->second.first) return Answer::kUnknown;
  const std::vector<std::vector<Literal>>& terms = found->second.second;
  if (terms.empty()) return Answer::kUnreachable;  // false
  auto holds_at = [&](const std::vector<Literal>& term, const Eigen::VectorXd& m) {
    for (const Literal& lit : term) {
      const Atom& a = pb_.atoms[lit.atom];
      const double s = lit.negated ? -1.0 : 1.0;
      if (!(s * a.h.dot(m) <= LiteralRhs(a, lit.negated, sd[lit.atom]))) return false;
    }
    return true;
  };
  if (steps == 0) {
    for (const auto& term : terms)
      if (holds_at(term, from)) return Answer::kReachable;
    return Answer::kUnreachable;
  }
  const LinearSystem& sys = pb_.system;
  const int n = sys.n(), m = sys.m();
  const StateBounds& sb = pb_.state_bounds;
  const InputBounds& ib = pb_.input_bounds;
  // Columns: x[1..steps] (n each), then u[0..steps-1] (m each).
  auto xcol = [&](int k, int i) { return (k - 1) * n + i; };
  auto ucol = [&](int k, int j) { return steps * n + k * m + j; };
  SparseLp base;
  const int cols = steps * (n + m);
  base.objective = Eigen::VectorXd::Zero(cols);
  base.col_lower.resize(cols);
  base.col_upper.resize(cols);
  for (int k = 1; k <= steps; ++k)
    for (int i = 0; i < n; ++i) {
      const double lo = sb.lower(i), hi = sb.upper(i);
      base.col_lower(xcol(k, i)) = std::isfinite(lo) ? lo - 2 * sb.Slack(i, lo) : -INFINITY;
      base.col_upper(xcol(k, i)) = std::isfinite(hi) ? hi + 2 * sb.Slack(i, hi) : INFINITY;
    }
  const double itol = 2 * InputBounds::kTolerance;
  for (int k = 0; k < steps; ++k)
    for (int j = 0; j < m; ++j) {
      if (ib.is_box) {
        base.col_lower(ucol(k, j)) = ib.lower(j) - itol * (1 + std::abs(ib.lower(j)));
        base.col_upper(ucol(k, j)) = ib.upper(j) + itol * (1 + std::abs(ib.upper(j)));
      } else {
        base.col_lower(ucol(k, j)) = -INFINITY;
        base.col_upper(ucol(k, j)) = INFINITY;
      }
    }
  if (!ib.is_box)
    for (int k = 0; k < steps; ++k)
      for (int r = 0; r < ib.H.rows(); ++r) {
        const int row = base.AddRow(-INFINITY, ib.c(r) + itol * (1 + std::abs(ib.c(r))));
        for (int j = 0; j < m; ++j) base.Add(row, ucol(k, j), ib.H(r, j));
      }
  // Dynamics: x[k+1] - A x[k] - B u[k] = 0, x[0] = from (a constant).
  const Eigen::VectorXd ax0 = sys.A * from;
  for (int k = 0; k < steps; ++k)
    for (int i = 0; i < n; ++i) {
      const double rhs = k == 0 ? ax0(i) : 0.0;
      const int row = base.AddRow(rhs, rhs);
      base.Add(row, xcol(k + 1, i), 1.0);
      if (k > 0)
        for (int l = 0; l < n; ++l)
          if (sys.A(i, l) != 0.0) base.Add(row, xcol(k, l), -sys.A(i, l));
      for (int j = 0; j < m; ++j) base.Add(row, ucol(k, j), -sys.B(i, j));
    }
  bool unknown = false;
  for (const auto& term : terms) {
    SparseLp lp = base;
    for (const Literal& lit : term) {
      const Atom& a = pb_.atoms[lit.atom];
      const double s = lit.negated ? -1.0 : 1.0;
      const int row = lp.AddRow(-INFINITY, LiteralRhs(a, lit.negated, sd[lit.atom]));
      for (int i = 0; i < n; ++i) lp.Add(row, xcol(steps, i), s * a.h(i));
    }
    ++lp_solves_;
    const auto clp = internal::SolveSparseLp(lp, SparseLpSolver::kClp, nullptr, stop_);
    if (clp.status == SparseLpStatus::kOptimal || clp.status == SparseLpStatus::kUnbounded) return Answer::kReachable;
    if (clp.status != SparseLpStatus::kInfeasible) {
      unknown = true;
      continue;
    }
    ++lp_solves_;
    const auto glpk = internal::SolveSparseLp(lp, SparseLpSolver::kGlpk, nullptr, stop_);
    if (glpk.status == SparseLpStatus::kInfeasible) continue;
    // The solvers disagree (or GLPK failed): a point may exist; no verdict from this term.
    unknown = true;
  }
  return unknown ? Answer::kUnknown : Answer::kUnreachable;
}

}  // namespace idprtl
