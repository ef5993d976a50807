#pragma once
// A small dense linear-program interface over GLPK (private to the library).
//   minimize c'x  subject to  A x <= b,  lower <= x <= upper  (entries may be +-inf)

#include <Eigen/Dense>

namespace idprtl::internal {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kError };

struct LpResult {
  LpStatus status = LpStatus::kError;
  double objective = 0.0;
  Eigen::VectorXd x;
};

/// `presolve`: GLPK's LP presolver, which pays off on larger programs; on programs of a few
/// rows and columns it costs more than the simplex itself.
LpResult SolveLp(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                 bool presolve = true);

/// Frees GLPK's per-thread environment. Call at the end of a thread that solved LPs (GLPK keeps
/// one environment per thread and never frees it by itself).
void ReleaseLpThreadResources();

}  // namespace idprtl::internal
