// Pruning the Sparse-RRT by deadlines (deadline_prune.h, docs/time_bounds.md).

#include "search/deadline_prune.h"

#include <algorithm>
#include <cmath>

#include "common/lp.h"

namespace idprtl {
namespace internal {
namespace fsearch {
namespace {

constexpr long long kInf = kInfiniteBound;
long long Add(long long a, long long b) { return a >= kInf || b >= kInf ? kInf : std::min(kInf, a + b); }

// min over the (tolerance-widened) input set of c'u.
double MinOverInputs(const InputBounds& ib, const Eigen::VectorXd& c) {
  const double tol = 2 * InputBounds::kTolerance;
  if (ib.is_box) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < c.size(); ++j) {
      const double lo = ib.lower(j) - tol * (1 + std::abs(ib.lower(j)));
      const double hi = ib.upper(j) + tol * (1 + std::abs(ib.upper(j)));
      s += std::min(c(j) * lo, c(j) * hi);
    }
    return s;
  }
  Eigen::VectorXd b = ib.c;
  for (Eigen::Index r = 0; r < b.size(); ++r) b(r) += tol * (1 + std::abs(b(r)));
  const Eigen::VectorXd free_lo = Eigen::VectorXd::Constant(c.size(), -INFINITY);
  const Eigen::VectorXd free_hi = Eigen::VectorXd::Constant(c.size(), INFINITY);
  const LpResult r = SolveLp(c, ib.H, b, free_lo, free_hi, false);
  // The polytope is bounded (spec contract); without an optimum nothing is excluded.
  return r.status == LpStatus::kOptimal ? r.objective - 1e-9 * (1 + std::abs(r.objective)) : -INFINITY;
}

}  // namespace

DeadlinePrune::DeadlinePrune(const Problem& timed, int max_steps) {
  if (timed.formula.IsTimed()) Collect(timed, timed.formula.root(), 0, 0, false, max_steps);
  if (reqs_.size() > 32) reqs_.resize(32);
  const LinearSystem& sys = timed.system;
  for (Req& r : reqs_) {
    std::vector<std::vector<Literal>> dnf;
    if (!timed.formula.Dnf(r.node, 64, &dnf)) {
      r.hi = -1;  // (not kept: see below)
      continue;
    }
    for (const auto& lits : dnf) {
      Term t;
      t.H.resize(static_cast<Eigen::Index>(lits.size()), sys.n());
      t.g.resize(static_cast<Eigen::Index>(lits.size()));
      for (size_t i = 0; i < lits.size(); ++i) {
        const Atom& a = timed.atoms[lits[i].atom];
        const double s = lits[i].negated ? -1.0 : 1.0;
        t.H.row(static_cast<Eigen::Index>(i)) = s * a.h.transpose();
        t.g(static_cast<Eigen::Index>(i)) = s * a.a + 1e-7 * (1 + std::abs(a.a));
      }
      t.HA.push_back(t.H);
      t.off.push_back(Eigen::VectorXd::Zero(t.H.rows()));
      for (int k = 1; k <= r.hi; ++k) {
        const Eigen::MatrixXd HAB = t.HA.back() * sys.B;  // H A^{k-1} B
        Eigen::VectorXd o = t.off.back();
        for (Eigen::Index row = 0; row < HAB.rows(); ++row) o(row) += MinOverInputs(timed.input_bounds, HAB.row(row).transpose());
        t.off.push_back(o);
        t.HA.push_back(t.HA.back() * sys.A);
      }
      r.terms.push_back(std::move(t));
    }
  }
  reqs_.erase(std::remove_if(reqs_.begin(), reqs_.end(), [](const Req& r) { return r.hi < 0; }), reqs_.end());
}

// "node holds at some position in [lo, hi]": its necessary conditions "p at a position <= hi'".
void DeadlinePrune::Collect(const Problem& pb, int node, long long lo, long long hi, bool timed, int max_steps) {
  const Formula& f = pb.formula;
  const FormulaNode& n = f.node(node);
  if (n.kind == NodeKind::kTrue || n.kind == NodeKind::kFalse) return;
  if (f.IsPropositional(node)) {
    if (!timed || hi >= kInf || hi > max_steps) return;
    for (Req& r : reqs_)
      if (r.node == node) {
        r.hi = std::min<int>(r.hi, static_cast<int>(hi));
        return;
      }
    Req r;
    r.node = node;
    r.hi = static_cast<int>(hi);
    reqs_.push_back(std::move(r));
    return;
  }
  switch (n.kind) {
    case NodeKind::kAnd:
      Collect(pb, n.left, lo, hi, timed, max_steps);
      Collect(pb, n.right, lo, hi, timed, max_steps);
      return;
    case NodeKind::kUntil:  // g at t + j, a <= j <= b
      Collect(pb, n.right, Add(lo, n.lo), Add(hi, n.hi), timed || n.timed(), max_steps);
      return;
    case NodeKind::kRelease:  // G[a,b] g: g at t + a (a general R may be released by f)
      if (f.node(n.left).kind == NodeKind::kFalse)
        Collect(pb, n.right, Add(lo, n.lo), Add(hi, n.lo), timed || n.timed(), max_steps);
      return;
    default:
      return;  // an Or forces neither side
  }
}

bool DeadlinePrune::Reachable(const Req& r, const Eigen::VectorXd& mean, int steps) const {
  // Within `steps` (1..steps) from `mean`: some term's every face reachable at the same r.
  for (int k = 1; k <= steps; ++k)
    for (const Term& t : r.terms)
      if (((t.HA[k] * mean + t.off[k]).array() <= t.g.array()).all()) return true;
  return false;
}

unsigned DeadlinePrune::Met(const Eigen::VectorXd& mean, int index) const {
  unsigned bits = 0;
  for (int i = 0; i < size(); ++i) {
    if (index > reqs_[i].hi) continue;
    for (const Term& t : reqs_[i].terms)
      if (((t.H * mean).array() <= t.g.array()).all()) {
        bits |= 1u << i;
        break;
      }
  }
  return bits;
}

bool DeadlinePrune::Prunes(unsigned met, const Eigen::VectorXd& mean, int depth) const {
  for (int i = 0; i < size(); ++i) {
    if (met & (1u << i)) continue;
    const Req& r = reqs_[i];
    if (depth >= r.hi || !Reachable(r, mean, r.hi - depth)) return true;
  }
  return false;
}

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
