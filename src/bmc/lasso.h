// Internal to the discrete planner (bmc/): lassos of cells in canonical form, and the truth of
// the formula on a lasso of required sets (lasso.cc, with MinimizeRequired of idprtl/bmc.h).

#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include "idprtl/ltl.h"

namespace idprtl {
namespace internal {

// A lasso of cells in canonical form: merged repeats from position 1 on (across the
// wrap-around too), the loop's minimal period and the shortest prefix. Two lassos denote
// the same infinite destuttered sequence iff their canonical forms are equal.
template <class T>
struct Lasso {
  std::vector<T> cells;
  std::optional<int> loop;
};

template <class T>
std::vector<T> DestutterFromOne(const std::vector<T>& in) {
  std::vector<T> out;
  for (size_t i = 0; i < in.size(); ++i) {
    if (i >= 2 && in[i] == out.back()) continue;
    out.push_back(in[i]);
  }
  return out;
}

template <class T>
Lasso<T> Canonical(const std::vector<T>& cells, std::optional<int> loop) {
  if (!loop) return {DestutterFromOne(cells), std::nullopt};
  std::vector<T> p = DestutterFromOne(std::vector<T>(cells.begin(), cells.begin() + *loop));
  std::vector<T> q;
  for (size_t i = *loop; i < cells.size(); ++i)
    if (q.empty() || !(cells[i] == q.back())) q.push_back(cells[i]);
  while (q.size() > 1 && q.back() == q.front()) q.pop_back();
  if (p.size() >= 2 && p.back() == q.front()) p.pop_back();
  const size_t n = q.size();
  for (size_t period = 1; period < n; ++period) {
    if (n % period != 0) continue;
    bool periodic = true;
    for (size_t i = 0; i < n && periodic; ++i) periodic = q[i] == q[(i + period) % n];
    if (periodic) {
      q.resize(period);
      break;
    }
  }
  while (p.size() >= 2 && p.back() == q.back()) {
    p.pop_back();
    std::rotate(q.begin(), q.end() - 1, q.end());
  }
  Lasso<T> out;
  out.loop = static_cast<int>(p.size());
  out.cells = std::move(p);
  out.cells.insert(out.cells.end(), q.begin(), q.end());
  return out;
}

// A cell together with the required set chosen for it by the solver.
struct CellAndRequired {
  std::vector<int> label, required;
  bool operator==(const CellAndRequired&) const = default;
};

bool LeafHolds(const Formula& formula, int node, const std::vector<int>& set);

bool HoldsOnSets(const Formula& formula, const std::vector<std::vector<int>>& sets,
                 std::optional<int> loop);

}  // namespace internal
}  // namespace idprtl
