#pragma once
// The one place where the convex stage gets the covariances its chance atoms are checked
// against (private to the library). Today: S_k of the MLO recursion along given means, lap
// after lap for a loop. An execution model with feedback (S + D under `closed_loop`) plugs
// in here, and nowhere else.

#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

struct ChanceCovarianceRun {
  int laps = 0;            // laps unrolled after the first pass (0 without a loop)
  bool converged = true;   // the lap-start covariance converged within max_laps
};

/// Calls visit(position, S) for every covariance the run's chance atoms see: positions
/// 0..H of the first pass (with a loop, position H is reported as l) (means[0..H], means.size() = H + 1), then for a loop starting at l
/// every later lap's positions l..H-1 (position H of a lap is position l of the next), until
/// the lap-start covariance changes by at most `tolerance` (relative, max norm) or `max_laps`.
ChanceCovarianceRun VisitChanceCovariances(const BeliefDynamics& dynamics, const Belief& initial,
                                           const std::vector<Eigen::VectorXd>& means,
                                           std::optional<int> loop_start, int max_laps,
                                           double tolerance,
                                           const std::function<void(int, const Eigen::MatrixXd&)>& visit);

}  // namespace idprtl::internal
