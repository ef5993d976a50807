// The feasibility search's units (search_units.h).
#include "search/search_units.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace idprtl {
namespace internal {

double DecadeFactor(double range) {
  // The 1e-9 keeps a range of exactly 2 10^k (2 in the examples' inputs) in its decade
  // when log10 rounds down.
  return std::pow(10.0, -std::floor(std::log10(range / 2.0) + 1e-9));
}

std::vector<int> TwinClasses(const Problem& pb) {
  const LinearSystem& sys = pb.system;
  const int n = sys.n();
  // State i's signature: what the dynamics, the sensor and the disturbance do to it and with
  // it, each row and column sorted (so that a permutation of the other states, e.g. vx with
  // vy, does not tell twins apart). Exact equality: a spec's twins have the same numbers.
  auto sorted = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  std::vector<std::vector<double>> signature(n);
  for (int i = 0; i < n; ++i) {
    std::vector<double> row, column, input, sensor, noise;
    for (int j = 0; j < n; ++j)
      if (j != i) {
        row.push_back(sys.A(i, j));
        column.push_back(sys.A(j, i));
        noise.push_back(sys.disturbance(i, j));
      }
    for (int j = 0; j < sys.m(); ++j) input.push_back(sys.B(i, j));
    for (int j = 0; j < sys.C.rows(); ++j) sensor.push_back(sys.C(j, i));
    std::vector<double>& s = signature[i];
    s = {sys.A(i, i), sys.disturbance(i, i), pb.initial.covariance(i, i)};
    for (const std::vector<double>* part : {&row, &column, &input, &sensor, &noise}) {
      const std::vector<double> p = sorted(*part);  // (the same length for every state)
      s.insert(s.end(), p.begin(), p.end());
    }
  }
  std::vector<int> twin(n);
  for (int i = 0; i < n; ++i) {
    twin[i] = i;
    for (int j = 0; j < i; ++j)
      if (twin[j] == j && signature[j] == signature[i]) {
        twin[i] = j;
        break;
      }
  }
  return twin;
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
  // Twins share a factor (search_units.h): each class of states with the same signature whose
  // ranges lie within kTwinRangeRatio of each other gets the factor of their geometric mean.
  const std::vector<int> twin = TwinClasses(pb);
  for (int i = 0; i < n; ++i) {
    if (twin[i] != i) continue;  // (each class once, from its first state)
    double lo = u.state_range(i), hi = lo, log_sum = 0.0;
    int members = 0;
    for (int j = i; j < n; ++j)
      if (twin[j] == i) {
        lo = std::min(lo, u.state_range(j));
        hi = std::max(hi, u.state_range(j));
        log_sum += std::log(u.state_range(j));
        ++members;
      }
    if (members < 2 || !(hi < kTwinRangeRatio * lo)) continue;
    const double factor = DecadeFactor(std::exp(log_sum / members));
    for (int j = i; j < n; ++j)
      if (twin[j] == i) u.state_factor(j) = factor;
  }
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
