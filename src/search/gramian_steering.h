#pragma once
// Minimum-norm steering of the mean (MinimumNormSteering, steering.h) for a run of step counts
// T = 1, 2, ... at one (A, B), as the loop closing scans them (search_loop.cc, SteerExactly):
// the minimum-norm inputs over T steps are U = C_T^+ r = C_T' (W_T)^+ r, with the reachability
// Gramian W_T = C_T C_T' = sum_{j<T} A^j B B' A'^j (n x n), built once per T and kept. So a
// step count costs an n x n solve instead of a decomposition of the n x mT matrix C_T (the
// closed-loop quadrotor: 81 % of a 17 s search was spent in those decompositions). Like
// MinimumNormSteering, the solution is refined on the simulated residual; where it still
// misses the residual test (W_T is the square of C_T's conditioning), MinimumNormSteering
// decides.

#include <optional>
#include <vector>

#include <Eigen/Dense>

namespace idprtl::internal {

class GramianSteering {
 public:
  GramianSteering(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) : A_(A), B_(B) {}

  /// MinimumNormSteering(A, B, from, to, steps).
  std::optional<std::vector<Eigen::VectorXd>> Steer(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                                    int steps);

 private:
  void Ensure(int steps);

  Eigen::MatrixXd A_, B_;
  std::vector<Eigen::MatrixXd> powers_;  // powers_[j] = A^j B
  std::vector<Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>> gramians_;  // [T - 1]: W_T
  Eigen::MatrixXd sum_;  // W of the largest T built
};

}  // namespace idprtl::internal
