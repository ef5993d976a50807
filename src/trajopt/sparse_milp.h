#pragma once
// A mixed-integer linear program over a SparseLp (private to the library): some columns are
// binary. GLPK's branch and cut (glp_intopt) and COIN-OR CBC (the convex stage's default;
// docs/feasibility_search.md, "Disjunctions as a MILP", has the measurement that picked it).

#include <atomic>
#include <vector>

#include "trajopt/sparse_lp.h"

namespace idprtl::internal {

enum class SparseMilpSolver { kGlpk, kCbc };
enum class SparseMilpStatus {
  kFeasible,    // an integer-feasible point (the first one found, or an optimum)
  kInfeasible,  // proven: no integer-feasible point
  kTimeLimit,   // the time limit ran out before a point was found or infeasibility proven
  kError,
};

struct SparseMilpResult {
  SparseMilpStatus status = SparseMilpStatus::kError;
  Eigen::VectorXd x;  // iff kFeasible
  bool interrupted = false;  // kTimeLimit because the stop flag was raised
};

/// Solves the MILP whose columns `binaries` are restricted to {0, 1} (their bounds must lie in
/// [0, 1]); with `first_feasible`, stops at the first integer-feasible point. `seconds`: wall
/// clock limit; `stop` (may be null) is polled by GLPK's callback during the run, and by CBC
/// only before and after it (CBC's C interface has no event callback; the limit bounds the
/// wait): once raised the call returns kTimeLimit with `interrupted`.
SparseMilpResult SolveSparseMilp(const SparseLp& lp, const std::vector<int>& binaries, SparseMilpSolver solver,
                                 double seconds, bool first_feasible, const std::atomic<bool>* stop);

}  // namespace idprtl::internal
