#include "spec/polytope.h"

#include <cmath>
#include <limits>

#include "common/lp.h"

namespace idprtl {
namespace {
bool CheckNormalized(const Eigen::MatrixXd& H, const Eigen::VectorXd& c,
                     const std::vector<std::string>& input_names, std::string* why);
}  // namespace

bool CheckInputPolytope(const Eigen::MatrixXd& H, const Eigen::VectorXd& c,
                        const std::vector<std::string>& input_names, std::string* why) {
  const int m = static_cast<int>(H.cols());
  const int k = static_cast<int>(H.rows());
  for (int i = 0; i < k; ++i)
    if (H.row(i).cwiseAbs().maxCoeff() == 0.0) {
      *why = "row " + std::to_string(i) + " of H is all zeros";
      return false;
    }
  // The LPs run on a normalized copy: GLPK aborts the whole program ("invalid scale factor")
  // when coefficients span hundreds of orders of magnitude (e.g. 1e300 next to 1e-200). Each
  // row is divided by its largest |entry| (the same half-space), entries below 1e-12 of that
  // are dropped as numerically zero, and a row whose scaled offset overflows is vacuous
  // (c_i / max = +inf) or makes the polytope empty (-inf).
  constexpr double kNegligible = 1e-12;
  std::vector<int> kept;
  Eigen::MatrixXd Hn(k, m);
  Eigen::VectorXd cn(k);
  for (int i = 0; i < k; ++i) {
    const double scale = H.row(i).cwiseAbs().maxCoeff();
    Eigen::RowVectorXd row = H.row(i) / scale;
    for (int j = 0; j < m; ++j)
      if (std::abs(row(j)) < kNegligible) row(j) = 0.0;
    const double offset = c(i) / scale;
    if (std::isinf(offset) && offset < 0) {
      *why = "the input polytope H u <= c is empty";
      return false;
    }
    if (std::isinf(offset)) continue;
    Hn.row(static_cast<Eigen::Index>(kept.size())) = row;
    cn(static_cast<Eigen::Index>(kept.size())) = offset;
    kept.push_back(i);
  }
  return CheckNormalized(Hn.topRows(kept.size()), cn.head(kept.size()), input_names, why);
}

namespace {

bool CheckNormalized(const Eigen::MatrixXd& H, const Eigen::VectorXd& c,
                     const std::vector<std::string>& input_names, std::string* why) {
  using internal::LpStatus;
  const int m = static_cast<int>(H.cols());
  const int k = static_cast<int>(H.rows());
  const double inf = std::numeric_limits<double>::infinity();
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

}  // namespace
}  // namespace idprtl
