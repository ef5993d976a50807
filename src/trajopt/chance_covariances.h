#pragma once
// The one place where the convex stage gets the covariances its chance atoms and its input
// back-offs are checked against (private to the library): the chance covariance of
// ChanceModel (S under `mlo`, S + D under `closed_loop`) along given means, lap after lap for
// a loop, and the estimate covariance D that the executed-input back-offs
// q sqrt(H_r F D F' H_r') are computed from.

#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

struct ChanceCovarianceRun {
  int laps = 0;            // laps unrolled after the first pass (0 without a loop)
  bool converged = true;   // the lap-start S (and D under closed_loop) converged within max_laps
};

/// Calls visit(position, C, D) for every covariance the run's chance atoms see, with C =
/// model.Covariance(S, D) and D the estimate covariance at that position: positions 0..H of
/// the first pass (with a loop, position H is reported as l) (means[0..H], means.size() = H +
/// 1), then for a loop starting at l every later lap's positions l..H-1 (position H of a lap
/// is position l of the next), until the lap-start S and, under closed_loop, D change by at
/// most `tolerance` (relative, max norm) or `max_laps`. With `chance_step` (execution.noise:
/// expected, ExpectedNoiseLapStep) S and D are that recursion's S~ and D~ instead.
ChanceCovarianceRun VisitChanceCovariances(
    const BeliefDynamics& dynamics, const ChanceModel& model, const Belief& initial,
    const std::vector<Eigen::VectorXd>& means, std::optional<int> loop_start, int max_laps,
    double tolerance,
    const std::function<void(int, const Eigen::MatrixXd&, const Eigen::MatrixXd&)>& visit,
    const decltype(LapOptions::step)& chance_step = nullptr);

}  // namespace idprtl::internal
