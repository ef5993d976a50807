#include "trajopt/sparse_lp.h"

#include <glpk.h>

#include <ClpEventHandler.hpp>
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <vector>

#include "idprtl/interrupt.h"

namespace idprtl::internal {
namespace {

// GLPK's simplex has no callback: with a stop flag it runs in slices of kGlpkSliceIterations
// (glp_smcp::it_lim; iterations, not seconds, so the answer does not depend on the timing) and
// the flag is polled between them. An LP that needs fewer iterations is solved exactly as
// without the flag. After a first slice with the presolver (which leaves no basis behind) the
// slices continue from the basis of the last one, without it.
constexpr int kGlpkSliceIterations = 500;

}  // namespace

glp_prob* MakeGlpkProblem(const SparseLp& in) {
  const int n = in.cols(), m = in.rows();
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
  return lp;
}

namespace {

SparseLpResult SolveGlpk(const SparseLp& in, const std::atomic<bool>* stop) {
  const int n = in.cols(), m = in.rows();
  glp_term_out(GLP_OFF);
  glp_prob* lp = MakeGlpkProblem(in);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  if (stop) parm.it_lim = kGlpkSliceIterations;
  SparseLpResult r;
  int rc = glp_simplex(lp, &parm);
  while (stop && rc == GLP_EITLIM) {
    if (StopRaised(stop)) {
      glp_delete_prob(lp);
      throw Interrupted();
    }
    parm.presolve = GLP_OFF;
    rc = glp_simplex(lp, &parm);
  }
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

// CLP's dual simplex; `column_status` / `row_status`, when not empty, are the starting basis
// (ClpSimplex::Status values) and receive the final one.
// Ends CLP's simplex at the end of an iteration once the stop flag is raised (status 5).
class ClpStop : public ClpEventHandler {
 public:
  explicit ClpStop(const std::atomic<bool>* stop) : stop_(stop) {}
  int event(Event which) override { return which == endOfIteration && StopRaised(stop_) ? 0 : -1; }
  ClpEventHandler* clone() const override { return new ClpStop(*this); }

 private:
  const std::atomic<bool>* stop_;
};

SparseLpResult SolveClp(const SparseLp& in, const std::atomic<bool>* stop,
                        std::vector<unsigned char>* column_status = nullptr,
                        std::vector<unsigned char>* row_status = nullptr) {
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
  const bool warm = column_status && row_status && static_cast<int>(column_status->size()) == n &&
                    static_cast<int>(row_status->size()) == m;
  if (warm) {
    for (int j = 0; j < n; ++j) model.setColumnStatus(j, static_cast<ClpSimplex::Status>((*column_status)[j]));
    for (int i = 0; i < m; ++i) model.setRowStatus(i, static_cast<ClpSimplex::Status>((*row_status)[i]));
  }
  if (stop) {
    const ClpStop handler(stop);
    model.passInEventHandler(&handler);  // (CLP keeps a clone)
  }
  model.dual();
  const bool verdict = model.status() == 0 || model.status() == 1 || model.status() == 2;
  if (!verdict && StopRaised(stop)) throw Interrupted();  // nothing cached
  if (warm && !verdict) {
    // Neither verdict from the given basis (e.g. numerical trouble): solve again from scratch.
    column_status->clear();
    row_status->clear();
    return SolveClp(in, stop, column_status, row_status);
  }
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
  if (column_status && row_status) {
    column_status->resize(n);
    row_status->resize(m);
    for (int j = 0; j < n; ++j) (*column_status)[j] = static_cast<unsigned char>(model.getColumnStatus(j));
    for (int i = 0; i < m; ++i) (*row_status)[i] = static_cast<unsigned char>(model.getRowStatus(i));
  }
  return r;
}

std::uint64_t Mix(std::uint64_t h, std::uint64_t v) {
  v += 0x9e3779b97f4a7c15ULL + h;
  v = (v ^ (v >> 30)) * 0xbf58476d1ce4e5b9ULL;
  v = (v ^ (v >> 27)) * 0x94d049bb133111ebULL;
  return v ^ (v >> 31);
}

std::uint64_t Bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

std::uint64_t ColumnHash(const SparseLp& lp) {
  std::uint64_t h = Mix(0, static_cast<std::uint64_t>(lp.cols()));
  for (int j = 0; j < lp.cols(); ++j)
    h = Mix(Mix(Mix(h, Bits(lp.objective(j))), Bits(lp.col_lower(j))), Bits(lp.col_upper(j)));
  return h;
}

// Per row: its bounds and coefficients (in the order given).
std::vector<std::uint64_t> RowKeys(const SparseLp& lp) {
  std::vector<std::uint64_t> key(lp.rows());
  for (int i = 0; i < lp.rows(); ++i) key[i] = Mix(Bits(lp.row_lower[i]), Bits(lp.row_upper[i]));
  for (std::size_t k = 0; k < lp.entry_value.size(); ++k) {
    std::uint64_t& h = key[lp.entry_row[k]];
    h = Mix(Mix(h, static_cast<std::uint64_t>(lp.entry_col[k])), Bits(lp.entry_value[k]));
  }
  return key;
}

bool SameLp(const SparseLp& a, const SparseLp& b) {
  return a.cols() == b.cols() && a.rows() == b.rows() && a.entry_row == b.entry_row && a.entry_col == b.entry_col &&
         a.entry_value == b.entry_value && a.row_lower == b.row_lower && a.row_upper == b.row_upper &&
         a.objective == b.objective && a.col_lower == b.col_lower && a.col_upper == b.col_upper;
}

SparseLpResult SolveOne(const SparseLp& lp, SparseLpSolver solver, const std::atomic<bool>* stop) {
  return solver == SparseLpSolver::kGlpk ? SolveGlpk(lp, stop) : SolveClp(lp, stop);
}

// The cache keeps at most this many coefficients (over all its blocks; the newest block always).
constexpr std::size_t kCacheNonzeros = 4'000'000;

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

SparseLpResult SolveSparseLp(const SparseLp& lp, SparseLpSolver solver, SparseLpCache* cache,
                             const std::atomic<bool>* stop) {
  // A row without coefficients only constrains 0.
  std::vector<int> row_nnz(lp.rows(), 0);
  for (int i : lp.entry_row) ++row_nnz[i];
  for (int i = 0; i < lp.rows(); ++i) {
    if (row_nnz[i] == 0 && (lp.row_lower[i] > 0.0 || lp.row_upper[i] < 0.0)) {
      return SparseLpResult{SparseLpStatus::kInfeasible, 0.0, {}};
    }
  }
  // One block: looked up in the cache, else solved (warm-started from a block with the same
  // columns, when the cache has one) and remembered.
  auto solve_block = [&](const SparseLp& part) -> SparseLpResult {
    if (cache == nullptr) return SolveOne(part, solver, stop);
    std::vector<std::uint64_t> row_keys = RowKeys(part);
    const std::uint64_t column_hash = ColumnHash(part);
    std::uint64_t hash = column_hash;
    for (std::uint64_t k : row_keys) hash = Mix(hash, k);
    auto& entries = cache->entries_;
    for (auto it = entries.begin(); it != entries.end(); ++it)
      if (it->hash == hash && it->solver == solver && SameLp(it->lp, part)) {
        ++cache->hits_;
        SparseLpResult r = it->result;
        if (it != entries.begin()) entries.splice(entries.begin(), entries, it);
        return r;
      }
    SparseLpCache::Entry e;
    e.solver = solver;
    e.hash = hash;
    e.column_hash = column_hash;
    if (solver == SparseLpSolver::kClp) {
      for (const SparseLpCache::Entry& parent : entries) {
        if (parent.solver != solver || parent.column_hash != column_hash || parent.lp.cols() != part.cols() ||
            parent.column_status.empty())
          continue;
        // Rows matched by key (a multiset); a new row starts with its slack basic.
        std::unordered_multimap<std::uint64_t, int> rows_of;
        for (int i = 0; i < parent.lp.rows(); ++i) rows_of.emplace(parent.row_keys[i], i);
        e.column_status = parent.column_status;
        e.row_status.assign(part.rows(), static_cast<unsigned char>(ClpSimplex::basic));
        for (int i = 0; i < part.rows(); ++i) {
          auto found = rows_of.find(row_keys[i]);
          if (found == rows_of.end()) continue;
          e.row_status[i] = parent.row_status[found->second];
          rows_of.erase(found);
        }
        ++cache->warm_starts_;
        break;
      }
      ++cache->solves_;
      e.result = SolveClp(part, stop, &e.column_status, &e.row_status);
    } else {
      ++cache->solves_;
      e.result = SolveOne(part, solver, stop);
    }
    e.lp = part;
    e.row_keys = std::move(row_keys);
    SparseLpResult r = e.result;
    entries.push_front(std::move(e));
    std::size_t kept = 0, nonzeros = 0;
    for (const SparseLpCache::Entry& x : entries) {
      nonzeros += x.lp.entry_value.size();
      if (kept + 1 > cache->max_entries_ || (kept > 0 && nonzeros > kCacheNonzeros)) break;
      ++kept;
    }
    entries.resize(kept);
    return r;
  };
  int num_blocks = 0;
  const std::vector<int> block = SparseLpBlocks(lp, &num_blocks);
  if (num_blocks <= 1) return solve_block(lp);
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
  // The block found infeasible last time first: an infeasible LP is then often decided by one
  // block.
  std::vector<int> order(num_blocks);
  for (int b = 0; b < num_blocks; ++b) order[b] = b;
  if (cache != nullptr && cache->last_infeasible_ > 0 && cache->last_infeasible_ < num_blocks)
    std::rotate(order.begin(), order.begin() + cache->last_infeasible_, order.begin() + cache->last_infeasible_ + 1);
  SparseLpResult r;
  r.status = SparseLpStatus::kOptimal;
  r.x.resize(n);
  std::vector<Eigen::VectorXd> xs(num_blocks);
  bool unbounded = false;
  for (int b : order) {
    SparseLpResult part = solve_block(parts[b]);
    if (part.status == SparseLpStatus::kInfeasible) {
      if (cache != nullptr) cache->last_infeasible_ = b;
      return SparseLpResult{SparseLpStatus::kInfeasible, 0.0, {}};
    }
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
