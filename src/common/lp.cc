#include "common/lp.h"

#include <glpk.h>

#include <cmath>
#include <vector>

namespace idprtl::internal {

LpResult SolveLp(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, bool presolve) {
  const int n = static_cast<int>(c.size());
  const int m = static_cast<int>(A.rows());
  glp_term_out(GLP_OFF);
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MIN);
  if (m > 0) glp_add_rows(lp, m);
  glp_add_cols(lp, n);
  for (int i = 0; i < m; ++i) glp_set_row_bnds(lp, i + 1, GLP_UP, 0.0, b(i));
  for (int j = 0; j < n; ++j) {
    const bool lo = std::isfinite(lower(j)), hi = std::isfinite(upper(j));
    int type = lo && hi ? (lower(j) == upper(j) ? GLP_FX : GLP_DB) : lo ? GLP_LO : hi ? GLP_UP : GLP_FR;
    glp_set_col_bnds(lp, j + 1, type, lo ? lower(j) : 0.0, hi ? upper(j) : 0.0);
    glp_set_obj_coef(lp, j + 1, c(j));
  }
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0.0};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      if (A(i, j) != 0.0) {
        ia.push_back(i + 1);
        ja.push_back(j + 1);
        ar.push_back(A(i, j));
      }
  glp_load_matrix(lp, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = presolve ? GLP_ON : GLP_OFF;
  LpResult r;
  int rc = glp_simplex(lp, &parm);
  if (rc == GLP_ENOPFS || rc == GLP_ENODFS) {
    r.status = rc == GLP_ENOPFS ? LpStatus::kInfeasible : LpStatus::kUnbounded;
  } else if (rc != 0) {
    r.status = LpStatus::kError;
  } else {
    switch (glp_get_status(lp)) {
      case GLP_OPT: r.status = LpStatus::kOptimal; break;
      case GLP_NOFEAS: r.status = LpStatus::kInfeasible; break;
      case GLP_UNBND: r.status = LpStatus::kUnbounded; break;
      default: r.status = LpStatus::kError; break;
    }
  }
  if (r.status == LpStatus::kOptimal) {
    r.objective = glp_get_obj_val(lp);
    r.x.resize(n);
    for (int j = 0; j < n; ++j) r.x(j) = glp_get_col_prim(lp, j + 1);
  }
  glp_delete_prob(lp);
  return r;
}

void ReleaseLpThreadResources() { glp_free_env(); }

}  // namespace idprtl::internal
