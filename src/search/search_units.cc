// The feasibility search's units (search_units.h).
#include "search/search_units.h"

#include <algorithm>
#include <cmath>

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
  // The state each atom bounds alone (h with one nonzero entry), or -1.
  std::vector<int> alone(pb.atoms.size(), -1);
  for (std::size_t a = 0; a < pb.atoms.size(); ++a) {
    int nonzero = 0, at = -1;
    for (int j = 0; j < n; ++j)
      if (pb.atoms[a].h(j) != 0.0) ++nonzero, at = j;
    if (nonzero == 1) alone[a] = at;
  }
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
    for (std::size_t a = 0; a < pb.atoms.size(); ++a)
      if (alone[a] == i) take(pb.atoms[a].a / pb.atoms[a].h(i));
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
  u.atom_length.reserve(pb.atoms.size());
  for (const Atom& atom : pb.atoms) {
    const double norm = atom.h.cwiseQuotient(u.state_factor).norm();
    u.atom_length.push_back(norm > 0.0 && std::isfinite(norm) ? norm : 1.0);
  }
  return u;
}

}  // namespace internal
}  // namespace idprtl
