#pragma once
// An abstract path of the belief abstraction (design/abstraction.md): the data that the
// discrete layer (bmc) hands to the feasibility search (search). The two layers never
// include each other; they meet only through this type, in synthesis.

#include <optional>
#include <string>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl {

/// A destuttered lasso of cells c_0 .. c_K with an optional loop back to c_L.
/// Cells are sets of state subformulas, each given as a formula node id of
/// Problem::formula (a node listed by Formula::StateSubformulas()).
struct AbstractPath {
  /// Full labels: the state subformulas true at the cell's means (sorted node ids).
  std::vector<std::vector<int>> labels;
  /// Required sets Req_k ⊆ labels[k]: what the search must make true at beliefs in cell k
  /// (sorted node ids). As small as the formula allows.
  std::vector<std::vector<int>> required;
  /// Loop start L (index into the cells), or none for a finite path.
  std::optional<int> loop;
  /// The BMC bound at which the path was found.
  int bound = 0;

  int size() const { return static_cast<int>(required.size()); }
};

/// Text of a cell for people and plan files: the names of its subformulas.
std::vector<std::string> CellNames(const Problem& problem, const std::vector<int>& cell);

}  // namespace idprtl
