#pragma once
// The deterministic content of an idprtl problem, as both peers see it: the discrete-time
// linear dynamics, the input and state boxes, the start state (the initial mean) and the
// boxes of the predicates, plus an independent plan check over them.
//
// The check shares no code with idprtl's verifier (verify.h) or with OMPL: it re-simulates
// x[k+1] = A x[k] + B u[k] from the start state and tests every position against the boxes.

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl::peers {

/// An axis-aligned box over the states (infinite where a state is unconstrained).
struct Box {
  std::string name;
  Eigen::VectorXd lower, upper;

  /// lower < x < upper on every finite face (the vanishing-noise limit of the box atom).
  bool StrictlyContains(const Eigen::VectorXd& x) const;
  /// Some finite face is strictly violated (the limit of the negated box atom).
  bool StrictlyExcludes(const Eigen::VectorXd& x) const;
  /// Indices of the states with at least one finite face.
  std::vector<int> ConstrainedStates() const;
};

/// What a run must do: stay in the state box with inputs in the input box, keep out of
/// every `avoid` box, and visit the `sequence` boxes in order (consecutive targets may be
/// met at the same position, as in F(a & F(b & F c))).
struct DeterministicTask {
  std::string name;
  Eigen::MatrixXd A, B;
  double dt = 1.0;  // seconds per step; OMPL durations are whole multiples of it
  Eigen::VectorXd input_lower, input_upper;
  Eigen::VectorXd state_lower, state_upper;
  Eigen::VectorXd start;
  std::vector<Box> avoid;
  std::vector<Box> sequence;
  /// true: keep out of `avoid` at every position (G !obstacle); false: only before the last
  /// target is reached (!obstacle U goal).
  bool avoid_always = true;

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(B.cols()); }
  Eigen::VectorXd Step(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
    return A * x + B * u;
  }
};

/// The task of `problem` (its dynamics, input box, state box, initial mean) with the named
/// box predicates. Throws std::invalid_argument if the inputs are not a box, a bound is not
/// finite, or a name is not a box predicate.
DeterministicTask MakeTask(const Problem& problem, const std::vector<std::string>& avoid,
                           const std::vector<std::string>& sequence, bool avoid_always);

/// A state that a planner reports after `step` inputs, to be compared with the re-simulation.
struct ReportedState {
  int step = 0;
  Eigen::VectorXd state;
};

struct CheckResult {
  bool ok = false;
  std::string message;  // "ok: ..." or the first failure in words
  int steps = 0;        // number of inputs
};

/// Re-simulates `inputs` (one per discrete step) from task.start and checks: inputs in the
/// input box and states in the state box (tolerance 1e-9 (1 + |bound|)), reported states equal
/// to the re-simulated ones (relative 1e-9), the avoid boxes and the target sequence; with
/// `loop_start`, also that the run closes (x[H] = x[l], relative 1e-6).
CheckResult CheckRun(const DeterministicTask& task, const std::vector<Eigen::VectorXd>& inputs,
                     const std::vector<ReportedState>& reported = {},
                     std::optional<int> loop_start = std::nullopt);

}  // namespace idprtl::peers
