// The feasibility search's units (search_units.h).
#include "search/search_units.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idprtl {
namespace internal {

double DecadeFactor(double range) {
  // The 1e-9 keeps a range of exactly 2 10^k (2 in the examples' inputs) in its decade
  // when log10 rounds down.
  return std::pow(10.0, -std::floor(std::log10(range / 2.0) + 1e-9));
}

SearchUnits ComputeSearchUnits(const Problem& pb) {
  const int n = pb.system.n(), m = pb.system.m();
  SearchUnits u;
  u.state_range = Eigen::VectorXd::Constant(n, 10.0);  // the last resort: factor 1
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
  u.state_factor.resize(n);
  for (int i = 0; i < n; ++i) u.state_factor(i) = DecadeFactor(u.state_range(i));
  u.input_range = Eigen::VectorXd::Constant(m, 2.0);
  const InputBounds& ib = pb.input_bounds;
  if (ib.is_box && ib.lower.size() == m && ib.upper.size() == m)
    for (int j = 0; j < m; ++j) {
      const double w = ib.upper(j) - ib.lower(j);
      if (std::isfinite(w) && w > 0.0) u.input_range(j) = w;
    }
  u.input_factor.resize(m);
  for (int j = 0; j < m; ++j) u.input_factor(j) = DecadeFactor(u.input_range(j));
  return u;
}

}  // namespace internal
}  // namespace idprtl
