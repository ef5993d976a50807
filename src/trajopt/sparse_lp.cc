#include "trajopt/sparse_lp.h"

#include <glpk.h>

#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>
#include <algorithm>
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

SparseLpResult SolveOne(const SparseLp& lp, SparseLpSolver solver) {
  return solver == SparseLpSolver::kGlpk ? SolveGlpk(lp) : SolveClp(lp);
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

std::vector<int> SparseLpBlocks(const SparseLp& lp, int* num_blocks) {
  const int n = lp.cols();
  std::vector<int> parent(n);
  for (int j = 0; j < n; ++j) parent[j] = j;
  // The first column seen in each row; every later column of the row joins its set.
  std::vector<int> row_first(lp.rows(), -1);
  for (size_t k = 0; k < lp.entry_value.size(); ++k) {
    const int i = lp.entry_row[k], j = lp.entry_col[k];
    if (row_first[i] < 0) {
      row_first[i] = j;
    } else {
      const int a = Find(parent, row_first[i]), b = Find(parent, j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> block(n, -1), id_of_root(n, -1);
  int count = 0;
  for (int j = 0; j < n; ++j) {
    const int r = Find(parent, j);
    if (id_of_root[r] < 0) id_of_root[r] = count++;
    block[j] = id_of_root[r];
  }
  if (num_blocks != nullptr) *num_blocks = count;
  return block;
}

SparseLpResult SolveSparseLp(const SparseLp& lp, SparseLpSolver solver) {
  // A row without coefficients only constrains 0.
  std::vector<int> row_nnz(lp.rows(), 0);
  for (int i : lp.entry_row) ++row_nnz[i];
  for (int i = 0; i < lp.rows(); ++i) {
    if (row_nnz[i] == 0 && (lp.row_lower[i] > 0.0 || lp.row_upper[i] < 0.0)) {
      return SparseLpResult{SparseLpStatus::kInfeasible, 0.0, {}};
    }
  }
  int num_blocks = 0;
  const std::vector<int> block = SparseLpBlocks(lp, &num_blocks);
  if (num_blocks <= 1) return SolveOne(lp, solver);
  // Block-diagonal: no row couples two blocks and the objective is a sum over columns, so the
  // LP is the independent LPs of its blocks (optimal iff every block is; infeasible if any is).
  const int n = lp.cols();
  std::vector<int> local(n), block_cols(num_blocks, 0), block_rows(num_blocks, 0);
  for (int j = 0; j < n; ++j) local[j] = block_cols[block[j]]++;
  std::vector<int> row_block(lp.rows(), -1), row_local(lp.rows(), -1);
  for (size_t k = 0; k < lp.entry_value.size(); ++k) {
    const int i = lp.entry_row[k];
    if (row_block[i] < 0) row_block[i] = block[lp.entry_col[k]], row_local[i] = block_rows[row_block[i]]++;
  }
  std::vector<SparseLp> parts(num_blocks);
  for (int b = 0; b < num_blocks; ++b) {
    parts[b].objective.resize(block_cols[b]);
    parts[b].col_lower.resize(block_cols[b]);
    parts[b].col_upper.resize(block_cols[b]);
    parts[b].row_lower.resize(block_rows[b]);
    parts[b].row_upper.resize(block_rows[b]);
  }
  for (int j = 0; j < n; ++j) {
    SparseLp& p = parts[block[j]];
    p.objective(local[j]) = lp.objective(j);
    p.col_lower(local[j]) = lp.col_lower(j);
    p.col_upper(local[j]) = lp.col_upper(j);
  }
  for (int i = 0; i < lp.rows(); ++i) {
    if (row_block[i] < 0) continue;
    parts[row_block[i]].row_lower[row_local[i]] = lp.row_lower[i];
    parts[row_block[i]].row_upper[row_local[i]] = lp.row_upper[i];
  }
  for (size_t k = 0; k < lp.entry_value.size(); ++k) {
    const int i = lp.entry_row[k], j = lp.entry_col[k];
    parts[block[j]].Add(row_local[i], local[j], lp.entry_value[k]);
  }
  SparseLpResult r;
  r.status = SparseLpStatus::kOptimal;
  r.x.resize(n);
  std::vector<Eigen::VectorXd> xs(num_blocks);
  bool unbounded = false;
  for (int b = 0; b < num_blocks; ++b) {
    SparseLpResult part = SolveOne(parts[b], solver);
    if (part.status == SparseLpStatus::kInfeasible) return SparseLpResult{SparseLpStatus::kInfeasible, 0.0, {}};
    if (part.status == SparseLpStatus::kError) return SparseLpResult{SparseLpStatus::kError, 0.0, {}};
    if (part.status == SparseLpStatus::kUnbounded) {
      unbounded = true;  // keep going: a later block may still make the whole LP infeasible
      continue;
    }
    r.objective += part.objective;
    xs[b] = std::move(part.x);
  }
  if (unbounded) return SparseLpResult{SparseLpStatus::kUnbounded, 0.0, {}};
  for (int j = 0; j < n; ++j) r.x(j) = xs[block[j]](local[j]);
  return r;
}

}  // namespace idprtl::internal
