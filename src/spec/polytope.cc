#include "spec/polytope.h"

#include <cmath>
#include <limits>

#include "common/lp.h"

namespace idprtl {

bool CheckInputPolytope(const Eigen::MatrixXd& H, const Eigen::VectorXd& c,
                        const std::vector<std::string>& input_names, std::string* why) {
  using internal::LpStatus;
  const int m = static_cast<int>(H.cols());
  const int k = static_cast<int>(H.rows());
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < k; ++i)
    if (H.row(i).cwiseAbs().maxCoeff() == 0.0) {
      *why = "row " + std::to_string(i) + " of H is all zeros";
      return false;
    }
  // Chebyshev centre: maximize r s.t. H_i u + ||H_i|| r <= c_i, 0 <= r <= 1.
  Eigen::MatrixXd A(k, m + 1);
  A.leftCols(m) = H;
  for (int i = 0; i < k; ++i) A(i, m) = H.row(i).norm();
  Eigen::VectorXd obj = Eigen::VectorXd::Zero(m + 1);
  obj(m) = -1.0;
  Eigen::VectorXd lo = Eigen::VectorXd::Constant(m + 1, -inf), hi = Eigen::VectorXd::Constant(m + 1, inf);
  lo(m) = 0.0;
  hi(m) = 1.0;
  auto r = internal::SolveLp(obj, A, c, lo, hi);
  if (r.status == LpStatus::kInfeasible) {
    *why = "the input polytope H u <= c is empty";
    return false;
  }
  if (r.status != LpStatus::kOptimal || !(r.x(m) > 1e-9)) {
    *why = "the input polytope H u <= c is not full-dimensional";
    return false;
  }
  // Bounded: every coordinate has a finite min and max.
  Eigen::VectorXd lo2 = Eigen::VectorXd::Constant(m, -inf), hi2 = Eigen::VectorXd::Constant(m, inf);
  for (int j = 0; j < m; ++j)
    for (double s : {1.0, -1.0}) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
      e(j) = s;
      auto q = internal::SolveLp(e, H, c, lo2, hi2);
      if (q.status != LpStatus::kOptimal) {
        *why = "the input polytope H u <= c is unbounded: input '" + input_names[j] + "' has no " +
               (s > 0 ? "lower" : "upper") + " bound";
        return false;
      }
    }
  return true;
}

}  // namespace idprtl
