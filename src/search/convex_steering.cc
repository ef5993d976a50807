// Steering into a convex cell by one LP: see convex_steering.h.

#include "search/convex_steering.h"

#include <cmath>
#include <limits>

#include "trajopt/sparse_lp.h"

namespace idprtl::internal {

std::optional<std::vector<SteerLiteral>> ConvexCellLiterals(const Problem& pb, const std::vector<int>& nodes) {
  std::vector<SteerLiteral> out;
  for (int node : nodes) {
    std::vector<std::vector<Literal>> dnf;
    if (!pb.formula.Dnf(node, 1, &dnf) || dnf.size() != 1) return std::nullopt;
    for (const Literal& lit : dnf[0]) {
      const Atom& atom = pb.atoms[lit.atom];
      out.push_back({atom.h, atom.a, atom.q, lit.negated});
    }
  }
  return out;
}

std::optional<std::vector<Eigen::VectorXd>> SteerThroughConvexCells(
    const Problem& pb, const Eigen::VectorXd& m0, const std::vector<Eigen::MatrixXd>& covs,
    const std::vector<const std::vector<SteerLiteral>*>& at, int objective_position, const Eigen::VectorXd& target,
    const Eigen::VectorXd& state_weight, const Eigen::VectorXd& input_weight) {
  const LinearSystem& s = pb.system;
  const int n = s.n(), mi = s.m(), T = static_cast<int>(covs.size());
  if (T < 1 || static_cast<int>(at.size()) != T || objective_position < 1 || objective_position > T)
    return std::nullopt;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Objective: |m_p - target|_1 + |u|_1. Without the input term the arrivals came with
  // whatever velocity the sampled target had, and the stepping stones were crossed on one seed
  // of four (deepest cells 2-12 of 17 on the others); with it on all four, at target weights
  // 1, 0.1 and 0.01 alike (docs/discrete_layer.md).
  constexpr double kTargetWeight = 1.0;
  SparseLp lp;
  // Columns: inputs, then e >= |m_p - target| per state, then w >= |u| per input entry.
  const int ucols = T * mi, cols = ucols + n + ucols;
  lp.objective = Eigen::VectorXd::Zero(cols);
  lp.col_lower = Eigen::VectorXd::Constant(cols, -kInf);
  lp.col_upper = Eigen::VectorXd::Constant(cols, kInf);
  for (int i = 0; i < n; ++i) {
    lp.objective(ucols + i) = kTargetWeight * (state_weight.size() == n ? state_weight(i) : 1.0);
    lp.col_lower(ucols + i) = 0.0;
  }
  for (int j = 0; j < ucols; ++j) {
    lp.objective(ucols + n + j) = input_weight.size() == mi ? input_weight(j % mi) : 1.0;
    lp.col_lower(ucols + n + j) = 0.0;
    const int up = lp.AddRow(-kInf, 0.0), down = lp.AddRow(-kInf, 0.0);  // u - w <= 0, -u - w <= 0
    lp.Add(up, j, 1.0);
    lp.Add(up, ucols + n + j, -1.0);
    lp.Add(down, j, -1.0);
    lp.Add(down, ucols + n + j, -1.0);
  }
  // Input bounds H u_k <= c.
  const InputBounds& ib = pb.input_bounds;
  for (int k = 0; k < T; ++k)
    for (int r = 0; r < ib.H.rows(); ++r) {
      const int row = lp.AddRow(-kInf, ib.c(r) - 1e-6 * (1.0 + std::abs(ib.c(r))));  // inside GLPK's tolerance
      for (int j = 0; j < mi; ++j) lp.Add(row, k * mi + j, ib.H(r, j));
    }
  // m_k = c_k + M_k u (M_k: n x ucols).
  Eigen::VectorXd c = m0;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, ucols);
  auto add_literals = [&](const std::vector<SteerLiteral>& lits, const Eigen::MatrixXd& S) {
    for (const SteerLiteral& l : lits) {
      const double sd = std::sqrt(std::max(0.0, l.h.dot(S * l.h)));
      const double margin = 1e-6 * (1.0 + std::abs(l.a));
      const Eigen::RowVectorXd coef = l.h.transpose() * M;
      const double hc = l.h.dot(c);
      // h'm < a - q sd, or for a negation h'm > a + q sd.
      const int row = l.negated ? lp.AddRow(l.a + l.q * sd + margin - hc, kInf)
                                : lp.AddRow(-kInf, l.a - l.q * sd - margin - hc);
      for (int j = 0; j < ucols; ++j) lp.Add(row, j, coef(j));
    }
  };
  Eigen::VectorXd c_obj;
  Eigen::MatrixXd M_obj;
  for (int k = 1; k <= T; ++k) {
    M = s.A * M;
    M.middleCols((k - 1) * mi, mi) = s.B;
    c = s.A * c;
    for (int i = 0; i < n; ++i) {
      const double lo = pb.state_bounds.lower(i), hi = pb.state_bounds.upper(i);
      if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
      const int row = lp.AddRow(lo + 1e-6 * (1.0 + std::abs(lo)) - c(i), hi - 1e-6 * (1.0 + std::abs(hi)) - c(i));
      for (int j = 0; j < ucols; ++j) lp.Add(row, j, M(i, j));
    }
    if (at[k - 1]) add_literals(*at[k - 1], covs[k - 1]);
    if (k == objective_position) c_obj = c, M_obj = M;
  }
  for (int i = 0; i < n; ++i) {  // m_i - target_i <= e_i and target_i - m_i <= e_i at the objective's position
    const int up = lp.AddRow(-kInf, target(i) - c_obj(i)), down = lp.AddRow(-kInf, c_obj(i) - target(i));
    for (int j = 0; j < ucols; ++j) {
      lp.Add(up, j, M_obj(i, j));
      lp.Add(down, j, -M_obj(i, j));
    }
    lp.Add(up, ucols + i, -1.0);
    lp.Add(down, ucols + i, -1.0);
  }
  const SparseLpResult r = SolveSparseLp(lp, SparseLpSolver::kGlpk);
  if (r.status != SparseLpStatus::kOptimal) return std::nullopt;
  std::vector<Eigen::VectorXd> u(T);
  for (int k = 0; k < T; ++k) u[k] = r.x.segment(k * mi, mi);
  return u;
}

std::optional<std::vector<Eigen::VectorXd>> SteerIntoConvexCell(
    const Problem& pb, const Eigen::VectorXd& m0, const std::vector<Eigen::MatrixXd>& covs,
    const std::vector<SteerLiteral>* stay, const std::vector<SteerLiteral>& to, const Eigen::VectorXd& target,
    const Eigen::VectorXd& state_weight, const Eigen::VectorXd& input_weight) {
  const int T = static_cast<int>(covs.size());
  std::vector<const std::vector<SteerLiteral>*> at(std::max(T, 0), stay);
  if (T >= 1) at[T - 1] = &to;
  return SteerThroughConvexCells(pb, m0, covs, at, T, target, state_weight, input_weight);
}

}  // namespace idprtl::internal
