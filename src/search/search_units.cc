// The feasibility search's units (search_units.h).
#include "search/search_units.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idprtl {
namespace internal {

SearchUnits ComputeSearchUnits(const Problem& pb) {
  const int n = pb.system.n(), m = pb.system.m();
  SearchUnits u;
  u.state_range = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    const double lo = pb.state_bounds.lower(i), hi = pb.state_bounds.upper(i);
    if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) {
      u.state_range(i) = hi - lo;
      continue;
    }
    // The span of what bounds state i: its finite bounds, the atoms on it alone, m0_i.
    double a = pb.initial.mean(i), b = a;
    auto take = [&](double v) {
      if (!std::isfinite(v)) return;
      a = std::min(a, v);
      b = std::max(b, v);
    };
    take(lo);
    take(hi);
    for (const Atom& atom : pb.atoms) {
      int nonzero = 0;
      for (int j = 0; j < n; ++j) nonzero += atom.h(j) != 0.0;
      if (nonzero == 1 && atom.h(i) != 0.0) take(atom.a / atom.h(i));
    }
    if (b > a) {
      u.state_range(i) = b - a;
      continue;
    }
    const double var = pb.initial.covariance(i, i) + pb.system.disturbance(i, i);
    if (var > 0.0 && std::isfinite(var))
      u.state_range(i) = 10.0 * std::sqrt(var);
    else if (pb.initial.mean(i) != 0.0)
      u.state_range(i) = std::abs(pb.initial.mean(i));
  }
  u.state_factor = SearchUnits::kStateRange * u.state_range.cwiseInverse();
  u.lqr_state_factor = u.state_factor;
  for (int i = 0; i < n; ++i) {
    bool named = false;
    for (const Atom& atom : pb.atoms) named = named || atom.h(i) != 0.0;
    if (!named) u.lqr_state_factor(i) *= std::sqrt(SearchUnits::kUnnamedWeight);
  }
  u.input_range = Eigen::VectorXd::Ones(m);
  const InputBounds& ib = pb.input_bounds;
  if (ib.is_box && ib.lower.size() == m && ib.upper.size() == m)
    for (int j = 0; j < m; ++j) {
      const double w = ib.upper(j) - ib.lower(j);
      if (std::isfinite(w) && w > 0.0) u.input_range(j) = w;
    }
  u.input_factor = SearchUnits::kInputRange * u.input_range.cwiseInverse();
  return u;
}

}  // namespace internal
}  // namespace idprtl
