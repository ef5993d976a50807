#include "trajopt/sparse_milp.h"

#include <Cbc_C_Interface.h>
#include <glpk.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <vector>

#include "idprtl/interrupt.h"

namespace idprtl::internal {
namespace {

struct GlpkCallbackData {
  const std::atomic<bool>* stop = nullptr;
  bool first_feasible = false;
  bool interrupted = false;
  bool found = false;
};

void GlpkCallback(glp_tree* tree, void* info) {
  auto* d = static_cast<GlpkCallbackData*>(info);
  if (StopRaised(d->stop)) {
    d->interrupted = true;
    glp_ios_terminate(tree);
    return;
  }
  if (glp_ios_reason(tree) == GLP_IBINGO) {
    d->found = true;
    if (d->first_feasible) glp_ios_terminate(tree);
  }
}

SparseMilpResult SolveGlpk(const SparseLp& in, const std::vector<int>& binaries, double seconds, bool first_feasible,
                           const std::atomic<bool>* stop) {
  const int n = in.cols();
  glp_term_out(GLP_OFF);
  glp_prob* lp = MakeGlpkProblem(in);
  for (int j : binaries) glp_set_col_kind(lp, j + 1, GLP_BV);
  GlpkCallbackData data{stop, first_feasible, false, false};
  glp_iocp parm;
  glp_init_iocp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  parm.tm_lim = static_cast<int>(std::clamp(seconds, 0.001, 2.0e6) * 1000.0);
  parm.cb_func = GlpkCallback;
  parm.cb_info = &data;
  // The feasibility pump finds a first point of such big-M models early.
  parm.fp_heur = GLP_ON;
  if (first_feasible) {
    parm.bt_tech = GLP_BT_DFS;  // depth first: to a leaf soon
  }
  const int rc = glp_intopt(lp, &parm);
  const int st = glp_mip_status(lp);
  SparseMilpResult r;
  r.interrupted = data.interrupted;
  if (!data.interrupted && (st == GLP_OPT || st == GLP_FEAS)) {
    r.status = SparseMilpStatus::kFeasible;
    r.x.resize(n);
    for (int j = 0; j < n; ++j) r.x(j) = glp_mip_col_val(lp, j + 1);
  } else if (data.interrupted || rc == GLP_ETMLIM) {
    r.status = SparseMilpStatus::kTimeLimit;
  } else if (rc == GLP_ENOPFS || (rc == 0 && st == GLP_NOFEAS)) {
    r.status = SparseMilpStatus::kInfeasible;
  } else {
    r.status = SparseMilpStatus::kError;
  }
  glp_delete_prob(lp);
  return r;
}

// CBC's C interface has no event callback (its cut callback cannot end a run safely: cutting
// every node off from it corrupts CBC 2.10's heap). The stop flag is polled before and after a
// run, whose wall-clock limit (timeMode elapsed) bounds the wait: the convex stage gives each MIP
// at most Options::milp_time_limit (1 s by default).
SparseMilpResult SolveCbc(const SparseLp& in, const std::vector<int>& binaries, double seconds, bool first_feasible,
                          const std::atomic<bool>* stop) {
  const int n = in.cols(), m = in.rows();
  SparseMilpResult r;
  if (StopRaised(stop)) {
    r.status = SparseMilpStatus::kTimeLimit;
    r.interrupted = true;
    return r;
  }
  // Column-major (CSC) from the triplets.
  std::vector<CoinBigIndex> start(n + 1, 0);
  for (int c : in.entry_col) ++start[c + 1];
  for (int j = 0; j < n; ++j) start[j + 1] += start[j];
  std::vector<int> index(in.entry_value.size());
  std::vector<double> value(in.entry_value.size());
  std::vector<CoinBigIndex> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < in.entry_value.size(); ++k) {
    const CoinBigIndex p = fill[in.entry_col[k]]++;
    index[p] = in.entry_row[k];
    value[p] = in.entry_value[k];
  }
  auto finite = [](double v) { return std::isfinite(v) ? v : (v > 0 ? DBL_MAX : -DBL_MAX); };
  std::vector<double> cl(n), cu(n), obj(n), rl(m), ru(m);
  for (int j = 0; j < n; ++j) cl[j] = finite(in.col_lower(j)), cu[j] = finite(in.col_upper(j)), obj[j] = in.objective(j);
  for (int i = 0; i < m; ++i) rl[i] = finite(in.row_lower[i]), ru[i] = finite(in.row_upper[i]);
  Cbc_Model* model = Cbc_newModel();
  Cbc_setLogLevel(model, 0);
  Cbc_loadProblem(model, n, m, start.data(), index.data(), value.data(), cl.data(), cu.data(), obj.data(), rl.data(),
                  ru.data());
  for (int j : binaries) Cbc_setInteger(model, j);
  Cbc_setMaximumSeconds(model, std::max(0.001, seconds));
  if (first_feasible) Cbc_setMaximumSolutions(model, 1);
  Cbc_setParameter(model, "timeMode", "elapsed");
  Cbc_solve(model);
  if (Cbc_isSecondsLimitReached(model) && Cbc_numberSavedSolutions(model) == 0) {
    r.status = SparseMilpStatus::kTimeLimit;  // (no verdict: never kInfeasible)
  } else if (Cbc_numberSavedSolutions(model) > 0 || (Cbc_isProvenOptimal(model) && !Cbc_isProvenInfeasible(model))) {
    const double* x = Cbc_getColSolution(model);
    r.status = SparseMilpStatus::kFeasible;
    r.x = Eigen::Map<const Eigen::VectorXd>(x, n);
  } else if (Cbc_isProvenInfeasible(model)) {
    r.status = SparseMilpStatus::kInfeasible;
  } else if (Cbc_isSecondsLimitReached(model)) {
    r.status = SparseMilpStatus::kTimeLimit;
  } else {
    r.status = SparseMilpStatus::kError;
  }
  Cbc_deleteModel(model);
  if (StopRaised(stop) && r.status != SparseMilpStatus::kFeasible) r.status = SparseMilpStatus::kTimeLimit, r.interrupted = true;
  return r;
}

}  // namespace

SparseMilpResult SolveSparseMilp(const SparseLp& lp, const std::vector<int>& binaries, SparseMilpSolver solver,
                                 double seconds, bool first_feasible, const std::atomic<bool>* stop) {
  return solver == SparseMilpSolver::kGlpk ? SolveGlpk(lp, binaries, seconds, first_feasible, stop)
                                           : SolveCbc(lp, binaries, seconds, first_feasible, stop);
}

}  // namespace idprtl::internal
