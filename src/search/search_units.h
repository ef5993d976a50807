// Internal to the feasibility search: its units (issue 25, item 2). The search's distances
// (nearest neighbours, SST's witnesses), its LQR steering weights, its vertex cost and the
// convex steering's target term are taken in coordinates where every state has the same
// range, so that the search does the same thing when a spec is rewritten in other units
// (x' = T x with T diagonal; spec-format.md, "A verdict must not change when a state is
// rescaled"). Before, they were in the spec's own units: a state in millimetres beside one in
// metres weighed a million times more in the LQR and dominated every distance.
#pragma once

#include <Eigen/Dense>

#include "idprtl/problem.h"

namespace idprtl {
namespace internal {

struct SearchUnits {
  /// The range every state has in the search's coordinates: 10, the range of the examples'
  /// positions (the radii and weights of FeasibilitySearch::Options were chosen there).
  static constexpr double kStateRange = 10.0;
  /// The range every input has in the steering's weights: 2, the examples' input range.
  static constexpr double kInputRange = 2.0;

  /// Per state, its range in the spec's units (`StateRange`), and the factor that takes a
  /// length in the spec's units to the search's: kStateRange / range.
  Eigen::VectorXd state_range, state_factor;
  /// The LQR steering's state weights Q = w D^2 take D = lqr_state_factor: state_factor for
  /// the states that the atoms name (h_i != 0 for some atom), and sqrt(kUnnamedWeight) times
  /// it for the others (velocities, say). The steering's task is to bring the named states
  /// into regions; the others need only stay in their bounds. (With the full weight on a
  /// double integrator's velocities, whose ranges are a third of the positions', the LQR
  /// chased the sampled velocities: the quadrotor took 2-3x longer.)
  Eigen::VectorXd lqr_state_factor;
  static constexpr double kUnnamedWeight = 0.1;
  /// Per input, its range (the input bounds' box width; 1 where the bounds are not a box or
  /// not finite) and kInputRange / range.
  Eigen::VectorXd input_range, input_factor;
};

/// The search's units for a problem. A state's range is, in this order: the width of its
/// state bounds where both are finite; else the span of its finite bounds, the thresholds of
/// the atoms that bound it alone (h with one nonzero entry) and its initial mean; else 10
/// times its initial standard deviation with one step's disturbance (sqrt(S0_ii + R_ii));
/// else |m0_i|; else 1. Each of these scales with the state's units, so the factors do too.
SearchUnits ComputeSearchUnits(const Problem& problem);

}  // namespace internal
}  // namespace idprtl
