#pragma once
// Plan shapes for the whole-horizon MILP of a timed formula (private to the synthesizer;
// ConvexStage::SolveHorizon, docs/time_bounds.md "Exact timing").

#include <optional>
#include <utility>
#include <vector>

#include "idprtl/formula.h"

namespace idprtl::internal {

/// (steps, loop start) of a plan.
using PlanShape = std::pair<int, std::optional<int>>;

/// The ladder of shapes the synthesizer retimes with and gives the MILP's own turns (a timed
/// formula), shortest first (smaller MILPs; a task done early fits a shorter plan):
///   - a bounded formula (every operator with a finite upper bound): plans without loop of
///     16, 32, 64, ... steps below its FormulaHorizon h, then h itself (at least 1), which
///     decides it: any longer run, lasso or not, has the same verdict as its first h + 1
///     positions (timed_unrolling.h);
///   - otherwise plans that end in a one-step loop (a hover) after s = 16, 32, ... < T steps
///     and after T, T the last step that any time bound names when the untimed operators count
///     no steps (F[0,40] g & G s: T = 40; G F[0,60] a: T = 60): (s + 1, s).
/// Shapes above `max_steps` are left out.
///
/// RetimeShapes: the shapes tried for a plan of the untimed over-approximation (`missed`)
/// that missed a time bound: for a bounded formula its FirstHorizonShapes (any other shape
/// has the verdict of its first h + 1 positions); otherwise, with d the smallest finite upper
/// bound of the formula, the missed plan's prefix with a loop of d steps when its own loop is
/// longer (G F[0,d] a needs a visit every d steps: a loop of at most d visiting a once
/// does), the missed shape itself, and the hover shapes of FirstHorizonShapes, shortest
/// first.
std::vector<PlanShape> FirstHorizonShapes(const Formula& formula, int max_steps);
std::vector<PlanShape> RetimeShapes(const Formula& formula, const PlanShape& missed, int max_steps);

}  // namespace idprtl::internal
