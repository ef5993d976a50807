#include "search/gramian_steering.h"

#include "idprtl/steering.h"

namespace idprtl::internal {

void GramianSteering::Ensure(int steps) {
  const int n = static_cast<int>(A_.rows());
  if (sum_.size() == 0) sum_ = Eigen::MatrixXd::Zero(n, n);
  while (static_cast<int>(gramians_.size()) < steps) {
    const int j = static_cast<int>(powers_.size());
    powers_.push_back(j == 0 ? B_ : Eigen::MatrixXd(A_ * powers_.back()));
    sum_ += powers_.back() * powers_.back().transpose();
    gramians_.emplace_back(sum_);
  }
}

std::optional<std::vector<Eigen::VectorXd>> GramianSteering::Steer(const Eigen::VectorXd& from,
                                                                   const Eigen::VectorXd& to, int steps) {
  if (steps <= 0) return std::nullopt;
  Ensure(steps);
  const int n = static_cast<int>(A_.rows());
  const int m = static_cast<int>(B_.cols());
  const auto& W = gramians_[steps - 1];
  std::vector<Eigen::VectorXd> U(steps, Eigen::VectorXd::Zero(m));
  // The mean after the inputs, without allocations (this runs for every step count scanned).
  Eigen::VectorXd x(n), next(n), lambda(n), residual(n);
  auto simulate = [&] {
    x = from;
    for (int k = 0; k < steps; ++k) {
      next.noalias() = A_ * x;
      next.noalias() += B_ * U[k];
      x.swap(next);
    }
  };
  for (int pass = 0; pass < 3; ++pass) {
    simulate();
    residual = to - x;
    lambda = W.solve(residual);
    // u_k = (A^{T-1-k} B)' lambda: the k-th block of C_T' lambda.
    for (int k = 0; k < steps; ++k) U[k].noalias() += powers_[steps - 1 - k].transpose() * lambda;
  }
  simulate();
  const double error = (to - x).norm();
  if (error <= 1e-10 * (1.0 + to.norm())) return U;
  return MinimumNormSteering(A_, B_, from, to, steps);
}

}  // namespace idprtl::internal
