#pragma once
// The belief abstraction of design/abstraction.md, computed explicitly: the realizable cells
// and the one-step transitions between them, each found by its own small Z3 query.
//
// This is the reference the discrete layer (bmc.h) is tested against, and a way to look at
// small problems. It is written apart from the BMC encoding and shares none of its code.
// Its cost grows with the number of realizable cells (up to 2^subformulas) and with the
// number of transitions; for large problems use DiscretePlanner instead.

#include <vector>

#include "idprtl/problem.h"

namespace idprtl {

/// The cells (sets of state subformulas, sorted formula node ids) and transitions of a
/// Problem's abstraction. Computed once in the constructor; copyable and movable.
class ExplicitAbstraction {
 public:
  /// Throws std::runtime_error if Z3 fails (it never times out: no limit is set).
  explicit ExplicitAbstraction(const Problem& problem);

  /// Formula::StateSubformulas() of the problem's formula.
  const std::vector<int>& state_subformulas() const { return subformulas_; }
  /// label(b_0): the subformulas true at the initial belief, with its covariance.
  const std::vector<int>& initial_label() const { return initial_label_; }
  /// The realizable cells: every label L(m) of a mean m inside state_bounds, sorted.
  const std::vector<std::vector<int>>& cells() const { return cells_; }
  /// successors()[i]: indices of the cells c' with cells()[i] -> c' (some z in R(c_i), some
  /// admissible u with A z + B u in R(c') and inside state_bounds), sorted.
  const std::vector<std::vector<int>>& successors() const { return successors_; }
  /// Indices of the cells reachable in one step from the initial mean exactly.
  const std::vector<int>& initial_successors() const { return initial_successors_; }

 private:
  std::vector<int> subformulas_;
  std::vector<int> initial_label_;
  std::vector<std::vector<int>> cells_;
  std::vector<std::vector<int>> successors_;
  std::vector<int> initial_successors_;
};

}  // namespace idprtl
