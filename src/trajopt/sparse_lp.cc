#include "trajopt/sparse_lp.h"

#include <glpk.h>

#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>
#include <cmath>
#include <limits>
#include <vector>

namespace idprtl::internal {
namespace {

SparseLpResult SolveGlpk(const SparseLp& in) {
  const int n = in.cols(), m = in.rows();
  glp_term_out(GLP_OFF);
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  auto bound_type = [](double lo, double hi) {
    const bool l = std::isfinite(lo), h = std::isfinite(hi);
    return l && h ? (lo == hi ? GLP_FX : GLP_DB) : l ? GLP_LO : h ? GLP_UP : GLP_FR;
  };
  if (m > 0) glp_add_rows(lp, m);
  if (n > 0) glp_add_cols(lp, n);
  for (int i = 0; i < m; ++i) {
    const double lo = in.row_lower[i], hi = in.row_upper[i];
    glp_set_row_bnds(lp, i + 1, bound_type(lo, hi), std::isfinite(lo) ? lo : 0.0, std::isfinite(hi) ? hi : 0.0);
  }
  for (int j = 0; j < n; ++j) {
    const double lo = in.col_lower(j), hi = in.col_upper(j);
    glp_set_col_bnds(lp, j + 1, bound_type(lo, hi), std::isfinite(lo) ? lo : 0.0, std::isfinite(hi) ? hi : 0.0);
    glp_set_obj_coef(lp, j + 1, in.objective(j));
  }
  const int nnz = static_cast<int>(in.entry_value.size());
  std::vector<int> ia(nnz + 1), ja(nnz + 1);
  std::vector<double> ar(nnz + 1);
  for (int k = 0; k < nnz; ++k) {
    ia[k + 1] = in.entry_row[k] + 1;
    ja[k + 1] = in.entry_col[k] + 1;
    ar[k + 1] = in.entry_value[k];
  }
  glp_load_matrix(lp, nnz, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  SparseLpResult r;
  const int rc = glp_simplex(lp, &parm);
  if (rc == GLP_ENOPFS) {
    r.status = SparseLpStatus::kInfeasible;
  } else if (rc == GLP_ENODFS) {
    r.status = SparseLpStatus::kUnbounded;
  } else if (rc == 0) {
    switch (glp_get_status(lp)) {
      case GLP_OPT: r.status = SparseLpStatus::kOptimal; break;
      case GLP_NOFEAS: r.status = SparseLpStatus::kInfeasible; break;
      case GLP_UNBND: r.status = SparseLpStatus::kUnbounded; break;
      default: r.status = SparseLpStatus::kError; break;
    }
  }
  if (r.status == SparseLpStatus::kOptimal) {
    r.objective = glp_get_obj_val(lp);
    r.x.resize(n);
    for (int j = 0; j < n; ++j) r.x(j) = glp_get_col_prim(lp, j + 1);
  }
  glp_delete_prob(lp);
  return r;
}

SparseLpResult SolveClp(const SparseLp& in) {
  const int n = in.cols(), m = in.rows();
  const double inf = COIN_DBL_MAX;
  auto clip = [inf](double v) { return std::isfinite(v) ? v : (v > 0 ? inf : -inf); };
  std::vector<double> cl(n), cu(n), obj(n), rl(m), ru(m);
  for (int j = 0; j < n; ++j) cl[j] = clip(in.col_lower(j)), cu[j] = clip(in.col_upper(j)), obj[j] = in.objective(j);
  for (int i = 0; i < m; ++i) rl[i] = clip(in.row_lower[i]), ru[i] = clip(in.row_upper[i]);
  const int nnz = static_cast<int>(in.entry_value.size());
  CoinPackedMatrix matrix(false, in.entry_row.data(), in.entry_col.data(), in.entry_value.data(), nnz);
  // A matrix built from triplets has as many rows/columns as its largest index; pad it.
  matrix.setDimensions(m, n);
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(matrix, cl.data(), cu.data(), obj.data(), rl.data(), ru.data());
  model.setOptimizationDirection(1.0);
  model.dual();
  SparseLpResult r;
  switch (model.status()) {
    case 0: r.status = SparseLpStatus::kOptimal; break;
    case 1: r.status = SparseLpStatus::kInfeasible; break;
    case 2: r.status = SparseLpStatus::kUnbounded; break;
    default: r.status = SparseLpStatus::kError; break;
  }
  if (r.status == SparseLpStatus::kOptimal) {
    r.objective = model.objectiveValue();
    r.x = Eigen::Map<const Eigen::VectorXd>(model.primalColumnSolution(), n);
  }
  return r;
}

}  // namespace

SparseLpResult SolveSparseLp(const SparseLp& lp, SparseLpSolver solver) {
  return solver == SparseLpSolver::kGlpk ? SolveGlpk(lp) : SolveClp(lp);
}

}  // namespace idprtl::internal
