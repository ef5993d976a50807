// Lassos of required sets: the truth of the formula on them (HoldsOnSets) and the
// minimization of the required sets that keeps it (MinimizeRequired, idprtl/bmc.h).

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <vector>

#include "bmc/lasso.h"
#include "idprtl/bmc.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

bool LeafHolds(const Formula& formula, int node, const std::vector<int>& set) {
  const NodeKind kind = formula.node(node).kind;
  if (kind == NodeKind::kTrue) return true;
  if (kind == NodeKind::kFalse) return false;
  return std::binary_search(set.begin(), set.end(), node);
}

bool HoldsOnSets(const Formula& formula, const std::vector<std::vector<int>>& sets,
                 std::optional<int> loop) {
  return HoldsOnLasso(formula, static_cast<int>(sets.size()), loop, LeafLevel::kStateSubformulas,
                      [&](int node, int k) { return LeafHolds(formula, node, sets[k]); });
}

}  // namespace internal

using internal::HoldsOnSets;
using internal::LeafHolds;

std::vector<std::vector<int>> MinimizeRequired(const Formula& formula,
                                               const std::vector<std::vector<int>>& start,
                                               std::optional<int> loop) {
  std::vector<std::vector<int>> sets = start;
  for (auto& set : sets) {
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
    std::erase_if(set, [&](int node) { return formula.node(node).kind == NodeKind::kTrue; });
  }
  if (sets.empty() || !HoldsOnSets(formula, sets, loop))
    throw std::invalid_argument("MinimizeRequired: the formula does not hold on the start sets");
  // Each removal is checked by recomputing only the nodes above the removed subformula (the
  // same answers as evaluating the whole lasso again, which made this cubic: 258 cells of 33
  // subformulas each, visiting 128 boxes around 32 obstacles, took 8 s).
  LeafRemovalEvaluation ev(formula, static_cast<int>(sets.size()), loop,
                           [&](int node, int k) { return LeafHolds(formula, node, sets[k]); });
  for (size_t k = 0; k < sets.size(); ++k) {
    std::vector<int>& set = sets[k];
    for (size_t i = 0; i < set.size();) {
      if (ev.TryRemove(set[i], static_cast<int>(k))) {
        set.erase(set.begin() + i);  // not needed here
        continue;
      }
      ++i;
    }
  }
  return sets;
}

}  // namespace idprtl
