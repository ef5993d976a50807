// Scale-free tests on covariances (idprtl/covariance_tests.h).
#include "idprtl/covariance_tests.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idprtl {
namespace {

// d_i = sqrt(max(a_ii, b_ii, 0)).
Eigen::VectorXd JointScales(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::VectorXd d(a.rows());
  for (Eigen::Index i = 0; i < a.rows(); ++i) d(i) = std::sqrt(std::max({a(i, i), b(i, i), 0.0}));
  return d;
}

// 1/d_i where d_i > 0, else 1.
Eigen::VectorXd Inverse(const Eigen::VectorXd& d) {
  Eigen::VectorXd inv(d.size());
  for (Eigen::Index i = 0; i < d.size(); ++i) inv(i) = d(i) > 0 ? 1.0 / d(i) : 1.0;
  return inv;
}

double MinEigenvalue(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd sym = 0.5 * (M + M.transpose());
  if (!sym.allFinite()) return -std::numeric_limits<double>::infinity();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

// |x| / (d_i d_j) with 0/0 = 0 and x/0 = inf.
double Scaled(double x, double di, double dj) {
  x = std::abs(x);
  if (x == 0.0) return 0.0;
  // d_i d_j may underflow although each is positive: divide one at a time.
  const double s = di > 0 && dj > 0 ? x / di / dj : std::numeric_limits<double>::infinity();
  return std::isnan(s) ? std::numeric_limits<double>::infinity() : s;
}

}  // namespace

double ScaledChange(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::VectorXd d = JointScales(a, b);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) worst = std::max(worst, Scaled(a(i, j) - b(i, j), d(i), d(j)));
  return worst;
}

double ScaledMinEigenvalue(const Eigen::MatrixXd& M) {
  Eigen::VectorXd d(M.rows());
  for (Eigen::Index i = 0; i < M.rows(); ++i) d(i) = M(i, i) > 0 ? std::sqrt(M(i, i)) : 0.0;
  const Eigen::VectorXd inv = Inverse(d);
  return MinEigenvalue(inv.asDiagonal() * M * inv.asDiagonal());
}

bool IsPositiveDefiniteScaled(const Eigen::MatrixXd& M, double tolerance) {
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    if (!(M(i, i) > 0.0) || !std::isfinite(M(i, i))) return false;
  return ScaledMinEigenvalue(M) > tolerance;
}

bool IsPositiveSemidefiniteScaled(const Eigen::MatrixXd& M, double tolerance) {
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    if (!(M(i, i) >= 0.0) || !std::isfinite(M(i, i))) return false;
  return ScaledMinEigenvalue(M) >= -tolerance;
}

double ScaledAsymmetry(const Eigen::MatrixXd& M) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = i + 1; j < M.cols(); ++j)
      worst = std::max(worst, Scaled(M(i, j) - M(j, i), std::sqrt(std::abs(M(i, i))), std::sqrt(std::abs(M(j, j)))));
  return worst;
}

bool PsdOrderScaled(const Eigen::MatrixXd& larger, const Eigen::MatrixXd& smaller, double tolerance) {
  const Eigen::VectorXd inv = Inverse(JointScales(larger, smaller));
  const Eigen::MatrixXd diff = larger - smaller;
  // Rows and columns where both have no variance: equal there or not PSD at all.
  for (Eigen::Index i = 0; i < diff.rows(); ++i)
    if (!(std::max(larger(i, i), smaller(i, i)) > 0))
      for (Eigen::Index j = 0; j < diff.cols(); ++j)
        if (diff(i, j) != 0.0 || diff(j, i) != 0.0) return false;
  return MinEigenvalue(inv.asDiagonal() * diff * inv.asDiagonal()) >= -tolerance;
}

}  // namespace idprtl
