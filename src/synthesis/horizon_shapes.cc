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

std::vector<PlanShape> RetimeShapes(const Formula& formula, const PlanShape& missed, int max_steps) {
  if (FormulaHorizon(formula)) return FirstHorizonShapes(formula, max_steps);
  std::vector<PlanShape> shapes;
  auto add = [&](const PlanShape& s) {
    if (s.first >= 1 && s.first <= max_steps && std::find(shapes.begin(), shapes.end(), s) == shapes.end())
      shapes.push_back(s);
  };
  long long d = -1;  // the smallest finite upper bound
  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    if ((n.kind == NodeKind::kUntil || n.kind == NodeKind::kRelease) && n.hi != kInfiniteBound && n.hi > 0)
      d = d < 0 ? n.hi : std::min<long long>(d, n.hi);
  }
  if (missed.second && d > 0 && missed.first - *missed.second > d && *missed.second + d <= max_steps)
    add({static_cast<int>(*missed.second + d), missed.second});
  add(missed);
  for (const PlanShape& s : FirstHorizonShapes(formula, max_steps)) add(s);
  // Shortest first: the smaller MILPs are the quicker ones to answer.
  std::stable_sort(shapes.begin(), shapes.end(), [](const PlanShape& a, const PlanShape& b) { return a.first < b.first; });
  return shapes;
}

}  // namespace idprtl::internal
