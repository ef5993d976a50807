#include "deterministic_task.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace idprtl::peers {
namespace {

constexpr double kBoundTolerance = 1e-9;     // as InputBounds / StateBounds
constexpr double kReportedTolerance = 1e-9;  // planner's states against the re-simulation
constexpr double kLoopTolerance = 1e-6;      // as the plan contract

std::string VectorText(const Eigen::VectorXd& v) {
  std::ostringstream out;
  out.precision(10);
  out << "[";
  for (int i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

const Box* FindFirstEntered(const std::vector<Box>& boxes, const Eigen::VectorXd& x) {
  for (const Box& box : boxes)
    if (!box.StrictlyExcludes(x)) return &box;
  return nullptr;
}

}  // namespace

bool Box::StrictlyContains(const Eigen::VectorXd& x) const {
  for (int i = 0; i < x.size(); ++i) {
    if (std::isfinite(lower[i]) && !(x[i] > lower[i])) return false;
    if (std::isfinite(upper[i]) && !(x[i] < upper[i])) return false;
  }
  return true;
}

bool Box::StrictlyExcludes(const Eigen::VectorXd& x) const {
  for (int i = 0; i < x.size(); ++i) {
    if (std::isfinite(lower[i]) && x[i] < lower[i]) return true;
    if (std::isfinite(upper[i]) && x[i] > upper[i]) return true;
  }
  return false;
}

std::vector<int> Box::ConstrainedStates() const {
  std::vector<int> states;
  for (int i = 0; i < lower.size(); ++i)
    if (std::isfinite(lower[i]) || std::isfinite(upper[i])) states.push_back(i);
  return states;
}

DeterministicTask MakeTask(const Problem& problem, const std::vector<std::string>& avoid,
                           const std::vector<std::string>& sequence, bool avoid_always) {
  const std::string where = problem.source + ": ";
  if (!problem.input_bounds.is_box)
    throw std::invalid_argument(where + "the peer comparison needs box input bounds");
  DeterministicTask task;
  task.name = problem.name;
  task.A = problem.system.A;
  task.B = problem.system.B;
  task.dt = problem.system.dt;
  task.input_lower = problem.input_bounds.lower;
  task.input_upper = problem.input_bounds.upper;
  task.state_lower = problem.state_bounds.lower;
  task.state_upper = problem.state_bounds.upper;
  task.start = problem.initial.mean;
  task.avoid_always = avoid_always;
  if (!task.state_lower.allFinite() || !task.state_upper.allFinite() ||
      !task.input_lower.allFinite() || !task.input_upper.allFinite())
    throw std::invalid_argument(where + "the peer comparison needs finite state and input bounds");
  auto box = [&](const std::string& name) {
    const int index = problem.PredicateIndex(name);
    if (index < 0 || problem.predicates[index].kind != Predicate::Kind::kBox)
      throw std::invalid_argument(where + "'" + name + "' is not a box predicate");
    const Predicate& p = problem.predicates[index];
    return Box{name, p.box_lower, p.box_upper};
  };
  for (const std::string& name : avoid) task.avoid.push_back(box(name));
  for (const std::string& name : sequence) task.sequence.push_back(box(name));
  if (task.sequence.empty()) throw std::invalid_argument(where + "empty target sequence");
  return task;
}

CheckResult CheckRun(const DeterministicTask& task, const std::vector<Eigen::VectorXd>& inputs,
                     const std::vector<ReportedState>& reported, std::optional<int> loop_start) {
  CheckResult result;
  result.steps = static_cast<int>(inputs.size());
  auto fail = [&](const std::string& message) {
    result.ok = false;
    result.message = message;
    return result;
  };
  // Positions 0..H of the run.
  std::vector<Eigen::VectorXd> x{task.start};
  for (int k = 0; k < result.steps; ++k) {
    const Eigen::VectorXd& u = inputs[k];
    if (u.size() != task.m()) return fail("input " + std::to_string(k) + " has the wrong size");
    for (int i = 0; i < u.size(); ++i) {
      if (!std::isfinite(u[i]) ||
          u[i] < task.input_lower[i] - kBoundTolerance * (1 + std::abs(task.input_lower[i])) ||
          u[i] > task.input_upper[i] + kBoundTolerance * (1 + std::abs(task.input_upper[i])))
        return fail("input " + std::to_string(k) + " " + VectorText(u) +
                    " is outside the input box");
    }
    x.push_back(task.Step(x.back(), u));
  }
  for (int k = 0; k <= result.steps; ++k) {
    for (int i = 0; i < task.n(); ++i) {
      if (!std::isfinite(x[k][i]) ||
          x[k][i] < task.state_lower[i] - kBoundTolerance * (1 + std::abs(task.state_lower[i])) ||
          x[k][i] > task.state_upper[i] + kBoundTolerance * (1 + std::abs(task.state_upper[i])))
        return fail("state " + std::to_string(k) + " " + VectorText(x[k]) +
                    " is outside the state box");
    }
  }
  for (const ReportedState& r : reported) {
    if (r.step < 0 || r.step > result.steps)
      return fail("reported state at step " + std::to_string(r.step) + " is out of range");
    const double scale = 1.0 + x[r.step].cwiseAbs().maxCoeff();
    if (r.state.size() != task.n() ||
        !((r.state - x[r.step]).cwiseAbs().maxCoeff() <= kReportedTolerance * scale))
      return fail("reported state at step " + std::to_string(r.step) + " " + VectorText(r.state) +
                  " differs from the re-simulated " + VectorText(x[r.step]));
  }
  if (loop_start) {
    const int l = *loop_start;
    if (l < 0 || l >= result.steps) return fail("loop start out of range");
    const double scale = 1.0 + x[l].cwiseAbs().maxCoeff();
    if (!((x[result.steps] - x[l]).cwiseAbs().maxCoeff() <= kLoopTolerance * scale))
      return fail("the loop does not close: x[H] = " + VectorText(x[result.steps]) +
                  ", x[l] = " + VectorText(x[l]));
  }
  // Targets in order, each at the earliest position not before the previous one (earliest
  // matching finds a matching whenever one exists).
  int position = 0;
  std::ostringstream visits;
  for (const Box& target : task.sequence) {
    while (position <= result.steps && !target.StrictlyContains(x[position])) ++position;
    if (position > result.steps)
      return fail("target '" + target.name + "' is never reached" +
                  (visits.str().empty() ? "" : " after " + visits.str()));
    visits << (visits.str().empty() ? "" : ", ") << target.name << " at " << position;
  }
  const int avoid_until = task.avoid_always ? result.steps : position - 1;
  for (int k = 0; k <= avoid_until; ++k) {
    if (const Box* box = FindFirstEntered(task.avoid, x[k]))
      return fail("state " + std::to_string(k) + " " + VectorText(x[k]) + " is not outside '" +
                  box->name + "'");
  }
  result.ok = true;
  result.message = "ok: " + std::to_string(result.steps) + " steps, " + visits.str();
  return result;
}

}  // namespace idprtl::peers
