#pragma once
// Internal to src/search: steering into a convex cell by one small LP (FeasibilitySearch::
// Options::convex_steering, used on the refined paths of synthesis/refinement.h). The LQR
// steering moves only part of the way to its target each step, so between small convex cells
// separated by gaps (stepping stones) it leaves a cell into the gap before it reaches the next
// one. Here the inputs of T steps are chosen at once: positions 1..T-1 inside the current cell
// (when it is convex), position T inside the next one, with the chance back-offs of the
// covariances along the way (which do not depend on the inputs under constant noise), within
// the input and state bounds, as close (L1) as possible to a sampled target with the least L1
// input effort; with one cell of look-ahead where the cell after the next is convex too.

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl::internal {

struct SteerLiteral {
  Eigen::VectorXd h;
  double a = 0.0, q = 0.0;
  bool negated = false;
};

/// The literals of a required set whose nodes are all conjunctions of literals (a single DNF
/// term each, the constant `true` allowed); nullopt if some node is not convex.
std::optional<std::vector<SteerLiteral>> ConvexCellLiterals(const Problem& problem, const std::vector<int>& nodes);

/// Inputs u_0..u_{T-1}, T = covariances.size() >= 1, from mean m0: covariances[k-1] is the
/// chance covariance at position k; positions 1..T-1 satisfy `stay` (if given) and position T
/// satisfies `to`, each literal with a margin of 1e-6 (1 + |a|), all positions inside the state
/// bounds, the inputs inside the input bounds (both by 1e-6 (1 + |bound|), beyond GLPK's
/// tolerance); minimizes |D_x (m_T - target)|_1 + sum_k |D_u u_k|_1, D_x = diag(state_weight)
/// and D_u = diag(input_weight) (the search's units, search_units.h; identity where empty).
/// nullopt if the LP is infeasible (or fails).
std::optional<std::vector<Eigen::VectorXd>> SteerIntoConvexCell(
    const Problem& problem, const Eigen::VectorXd& m0, const std::vector<Eigen::MatrixXd>& covariances,
    const std::vector<SteerLiteral>* stay, const std::vector<SteerLiteral>& to, const Eigen::VectorXd& target,
    const Eigen::VectorXd& state_weight = Eigen::VectorXd(), const Eigen::VectorXd& input_weight = Eigen::VectorXd());

/// The same over several cells: position k (1..T) satisfies at[k-1] (nullptr: only the
/// bounds), the objective is |D_x (m_p - target)|_1 + |D_u u|_1 at p = objective_position. Used to
/// look one cell ahead: entering the next cell with a state from which the cell after it is reachable.
std::optional<std::vector<Eigen::VectorXd>> SteerThroughConvexCells(
    const Problem& problem, const Eigen::VectorXd& m0, const std::vector<Eigen::MatrixXd>& covariances,
    const std::vector<const std::vector<SteerLiteral>*>& at, int objective_position, const Eigen::VectorXd& target,
    const Eigen::VectorXd& state_weight = Eigen::VectorXd(), const Eigen::VectorXd& input_weight = Eigen::VectorXd());

}  // namespace idprtl::internal
