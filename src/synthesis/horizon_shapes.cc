#include "synthesis/horizon_shapes.h"

#include <algorithm>
#include <limits>

#include "trajopt/timed_unrolling.h"

namespace idprtl::internal {

namespace {
constexpr long long kFirstSteps = 16;
}  // namespace

std::vector<PlanShape> FirstHorizonShapes(const Formula& formula, int max_steps) {
  std::vector<PlanShape> shapes;
  if (const std::optional<long long> h = FormulaHorizon(formula)) {
    const long long steps = std::max<long long>(1, *h);
    for (long long s = kFirstSteps; s < steps && s <= max_steps; s *= 2) shapes.push_back({static_cast<int>(s), std::nullopt});
    if (steps <= max_steps) shapes.push_back({static_cast<int>(steps), std::nullopt});
    return shapes;
  }
  // The last step a time bound names, the untimed operators counting none.
  std::vector<long long> t(formula.size(), 0);
  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    if (n.kind == NodeKind::kAnd || n.kind == NodeKind::kOr) t[id] = std::max(t[n.left], t[n.right]);
    if (n.kind == NodeKind::kUntil || n.kind == NodeKind::kRelease) {
      const long long reach = n.hi == kInfiniteBound ? n.lo : n.hi;
      t[id] = reach + std::max(t[n.left], t[n.right]);
    }
  }
  const long long T = t[formula.root()];
  for (long long s = kFirstSteps; s < T && s + 1 <= max_steps; s *= 2)
    shapes.push_back({static_cast<int>(s + 1), static_cast<int>(s)});
  if (T + 1 <= max_steps) shapes.push_back({static_cast<int>(T + 1), static_cast<int>(T)});
  return shapes;
}

std::optional<PlanShape> DecidingShape(const Formula& formula) {
  const std::optional<long long> h = FormulaHorizon(formula);
  if (!h || *h > std::numeric_limits<int>::max()) return std::nullopt;
  return PlanShape{static_cast<int>(std::max<long long>(1, *h)), std::nullopt};
}

}  // namespace idprtl::internal
