#include "idprtl/problem.h"

#include <stdexcept>

#include <cmath>
#include <map>

namespace idprtl {

int LinearSystem::StateIndex(const std::string& name) const {
  for (size_t i = 0; i < state_names.size(); ++i)
    if (state_names[i] == name) return static_cast<int>(i);
  return -1;
}

double InputBounds::Violation(const Eigen::VectorXd& u, int* row) const {
  Eigen::VectorXd r = H * u - c;
  Eigen::Index i = 0;
  double v = r.maxCoeff(&i);
  if (row) *row = static_cast<int>(i);
  return v;
}

InputBounds InputBounds::Box(Eigen::VectorXd lower, Eigen::VectorXd upper) {
  InputBounds b;
  b.is_box = true;
  const int m = static_cast<int>(lower.size());
  b.H.setZero(2 * m, m);
  b.c.resize(2 * m);
  for (int j = 0; j < m; ++j) {
    b.H(2 * j, j) = 1.0;
    b.c(2 * j) = upper(j);
    b.H(2 * j + 1, j) = -1.0;
    b.c(2 * j + 1) = -lower(j);
  }
  b.lower = std::move(lower);
  b.upper = std::move(upper);
  return b;
}

bool InputBounds::Contains(const Eigen::VectorXd& u) const {
  if (u.size() != H.cols() || !u.allFinite()) return false;
  Eigen::VectorXd r = H * u - c;
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (r(i) > kTolerance * (1.0 + std::abs(c(i)))) return false;
  return true;
}

double StateBounds::Slack(Eigen::Index i, double bound) const {
  const double width = upper(i) - lower(i);
  return kTolerance * (std::isfinite(width) ? std::max(std::abs(bound), width) : 1.0 + std::abs(bound));
}

bool StateBounds::Contains(const Eigen::VectorXd& x, int* violated_index) const {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const bool ok = std::isfinite(x(i)) &&
                    x(i) >= lower(i) - Slack(i, lower(i)) &&
                    x(i) <= upper(i) + Slack(i, upper(i));
    if (!ok) {
      if (violated_index) *violated_index = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

std::vector<std::string> Problem::AtomNames() const {
  std::vector<std::string> names;
  names.reserve(atoms.size());
  for (const Atom& a : atoms) names.push_back(a.name);
  return names;
}

std::string Problem::NodeString(int node) const {
  std::map<int, std::string> aliases;
  for (const Predicate& p : predicates) {
    if (p.atoms.size() <= 1) continue;  // a single atom prints as its own name already
    aliases.emplace(p.node, p.name);
    aliases.emplace(p.negated_node, "!" + p.name);
  }
  return formula.ToString(node, AtomNames(), &aliases);
}

int Problem::PredicateIndex(const std::string& name) const {
  for (size_t i = 0; i < predicates.size(); ++i)
    if (predicates[i].name == name) return static_cast<int>(i);
  return -1;
}

void RequireUntimed(const Problem& problem, const char* who) {
  if (problem.formula.IsTimed())
    throw std::invalid_argument(std::string(who) +
                                ": the formula has time bounds; this layer works on its untimed over-approximation "
                                "(UntimedProblem)");
}

Problem UntimedProblem(const Problem& problem) {
  Problem out = problem;
  if (problem.formula.IsTimed()) out.formula = problem.formula.Untimed();
  return out;
}

}  // namespace idprtl
