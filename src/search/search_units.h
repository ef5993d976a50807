// Internal to the feasibility search: its units (issue 25, item 2). The search's distances
// (nearest neighbours, SST's witnesses), its LQR steering weights, its vertex cost, its
// sampling windows, the equilibria it aims at and the convex steering's objective are taken
// in the search's coordinates, z_i = factor_i x_i, where each state's range is brought into
// the same decade, so that the search does the same thing when a spec is written in
// millimetres or kilometres instead of metres (x' = T x, T diagonal, powers of ten). Before,
// they were in the spec's own units: a state in millimetres beside one in metres weighed a
// million times more in the LQR and dominated every distance.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl {
namespace internal {

struct SearchUnits {
  /// Per state, its range in the spec's units (see ComputeSearchUnits), and the factor that
  /// takes a length in the spec's units to the search's: the power of ten that brings the
  /// range into [2, 20), where the examples' states lie (positions of 6-12 m, velocities of
  /// 3-4 m/s), so that the search's radii and weights, chosen there, keep their meaning. A
  /// state in millimetres gets 1e-3, one in kilometres 1e3: the search does the same thing
  /// in those units as in metres. The factor is a power of ten, not range / 10: that would
  /// also weigh a velocity of range 3 three times as much as a position of range 10 (the
  /// closed-loop quadrotor then took 3-6x longer, docs/semantics.md "Units").
  Eigen::VectorXd state_range, state_factor;
  /// Per input, its range (the input bounds' box width; 2 where the bounds are not a box or
  /// not finite) and its factor, by the same rule.
  Eigen::VectorXd input_range, input_factor;
  /// Per atom, |D^-1 h| with D = diag(state_factor) (1 where that is 0 or not finite): an
  /// atom's margin (in units of h'x) divided by it is the mean's distance to the atom's
  /// boundary in the search's units. The search's robustness and the convex stage's disjunct
  /// choice compare margins of different atoms this way.
  std::vector<double> atom_length;
};

/// 10^-floor(log10(range / 2)): the power of ten that brings `range` into [2, 20).
double DecadeFactor(double range);

/// Twins: states that the spec's numbers cannot tell apart, the x and y of a double
/// integrator, or one robot's position and another's in a team of equal robots. Two states are
/// twins when their signatures are equal: A_ii, R_ii and S0_ii, and, each sorted, row i and
/// column i of A without the diagonal, row i of B, column i of C and row i of R without the
/// diagonal. Returns, per state, the first state of its class.
std::vector<int> TwinClasses(const Problem& problem);

/// Twins whose ranges lie within this ratio share one factor (ComputeSearchUnits).
inline constexpr double kTwinRangeRatio = 100.0;

/// The search's units for a problem. A state's range is, in this order: the width of its
/// state bounds where both are finite; else the span of its finite bounds, the thresholds of
/// the atoms that bound it alone (h with one nonzero entry) and its initial mean; else 10
/// times its initial standard deviation with one step's disturbance (sqrt(S0_ii + R_ii));
/// else |m0_i|; else 10 (factor 1). Each of these scales with the state's units, so the factors do too.
/// Twins (TwinClasses) whose ranges lie within kTwinRangeRatio of each other share one factor,
/// the power of ten of their ranges' geometric mean. A workspace is one space: per state, a
/// 20 x 10 map would be searched as 2 x 10 (20 is in the next decade), and its nearest
/// neighbours, SST radii and LQR weights would stretch one axis tenfold (the held-out OMPL
/// gap, 20 x 10, took 3.5x as long as the same map at 19.99 x 10). Twins within one decade
/// keep their factor (their geometric mean is in it), so such specs are searched as before; a
/// whole class rewritten in other units keeps its twins and its search.
SearchUnits ComputeSearchUnits(const Problem& problem);

}  // namespace internal
}  // namespace idprtl
