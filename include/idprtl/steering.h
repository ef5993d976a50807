#pragma once
// Steering of Gaussian beliefs for the feasibility search (paper Algorithm 3, `Propagate`):
// the LQR gain (control.h), the L1-closest admissible input,
// minimum-norm exact steering of the mean (loop closing), the nearest equilibrium, and LQR
// steering runs under the MLO belief dynamics (belief.h).

#include <Eigen/Dense>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <functional>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/control.h"  // SolveDiscreteRiccati, LqrGain
#include "idprtl/problem.h"

namespace idprtl {

/// Thrown when the search's LQR steering has no gain for a spec (the Riccati equation does not
/// converge, even discounted: e.g. states in units so far apart that double arithmetic cannot
/// resolve the Riccati steps, docs/semantics.md "Units"). The synthesizer reports it as
/// `unknown` with its message; it is a std::invalid_argument for other callers.
class SteeringUnavailable : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The L1-closest admissible input: argmin ||u - reference||_1 subject to H u <= c
/// (Algorithm 3's projection). A box is clipped; a polytope is solved as a small LP over GLPK,
/// and the LP's answer is pulled towards the polytope's Chebyshev center by the few 1e-9 it
/// may stick out, so every returned input satisfies InputBounds::Contains. Copyable;
/// const methods may be called from several threads.
class InputProjector {
 public:
  explicit InputProjector(const InputBounds& bounds);
  Eigen::VectorXd Project(const Eigen::VectorXd& reference) const;
  /// A point well inside the admissible set (the box center or the Chebyshev center).
  const Eigen::VectorXd& center() const { return center_; }

 private:
  InputBounds bounds_;
  Eigen::VectorXd center_;
};

/// Minimum-norm inputs u[0..steps-1] that move the mean exactly from `from` to `to`:
///   U = C^+ (to - A^steps from),  C = [A^{steps-1} B, ..., A B, B]
/// (the paper's loop closing, Algorithm 3 line 3). Returns nullopt if `to` is not reachable in
/// `steps` steps (relative residual above 1e-10).
std::optional<std::vector<Eigen::VectorXd>> MinimumNormSteering(const Eigen::MatrixXd& A,
                                                                const Eigen::MatrixXd& B,
                                                                const Eigen::VectorXd& from,
                                                                const Eigen::VectorXd& to,
                                                                int steps);

/// Equilibria of the mean dynamics: pairs (x, u) with A x + B u = x. Copyable.
class EquilibriumSet {
 public:
  /// `state_scale` (n) and `input_scale` (m), where given, are the weights D_x, D_u of the
  /// norms below: the set is computed in the coordinates (D_x x, D_u u), so that its rank test
  /// and its nearest points do not depend on the units of the states and inputs.
  EquilibriumSet(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                 const Eigen::VectorXd& state_scale = Eigen::VectorXd(),
                 const Eigen::VectorXd& input_scale = Eigen::VectorXd());
  /// True when the only equilibrium is the origin with zero input.
  bool empty() const { return basis_.cols() == 0; }
  /// The equilibrium whose state is closest to x in the norm |D_x (.)|, with its input (the
  /// one of least |D_u u| for that state).
  void Nearest(const Eigen::VectorXd& x, Eigen::VectorXd* state, Eigen::VectorXd* input) const;

 private:
  int n_ = 0;
  Eigen::VectorXd state_scale_, input_scale_;  // D_x, D_u (ones when not given)
  Eigen::MatrixXd basis_;  // (n + m) x r, orthonormal basis of null([D_x (A - I) D_x^-1, D_x B D_u^-1])
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> state_part_;
};

/// Quadratic weights of the steering controllers: Q = state D_x^2, R = input D_u^2, with
/// D_x = diag(state_scale) and D_u = diag(input_scale) (identity where a scale is empty). The
/// feasibility search sets the scales to its units (the factors that give every state and
/// input the same range), so that its steering does not depend on the spec's units.
struct LqrWeights {
  double state = 1.0;
  double input = 1.0;
  Eigen::VectorXd state_scale;  // n, or empty
  Eigen::VectorXd input_scale;  // m, or empty
};

/// A steering run: inputs u[0..T-1] and beliefs b[0..T] (b[0] is the start).
struct SteeringRun {
  std::vector<Eigen::VectorXd> inputs;
  std::vector<Belief> beliefs;
};

/// LQR steering of beliefs for one Problem. Holds a BeliefDynamics, so one
/// instance must not be used from two threads at once. Copyable.
class BeliefSteering {
 public:
  /// Throws std::invalid_argument if the Riccati equation for the weights has no solution
  /// ((A, B) not stabilizable).
  BeliefSteering(const Problem& problem, const LqrWeights& weights);

  /// Algorithm 3 lines 11-15: T steps of u_k = Proj(u_eq - F (m_k - target)) from `start`,
  /// where u_eq is the equilibrium input of `target` (`target_input`, zero if the target is not
  /// an equilibrium). Where the next mean A m_k + B u_k would leave the state bounds, u_k is
  /// moved towards them (alternating projections onto the violated rows and the input bounds,
  /// a few rounds): the run saturates at a velocity bound, say, instead of leaving it. A run
  /// that stays inside the bounds is unchanged.
  SteeringRun SteerLqr(const Belief& start, const Eigen::VectorXd& target,
                       const Eigen::VectorXd& target_input, int steps) const;
  /// The same run, ended early: after the first belief b_k (k >= 1) with `stop(b_k)` true.
  /// Its inputs and beliefs are exactly the first k of the full run's.
  SteeringRun SteerLqr(const Belief& start, const Eigen::VectorXd& target,
                       const Eigen::VectorXd& target_input, int steps,
                       const std::function<bool(const Belief&)>& stop) const;

  const Eigen::MatrixXd& gain() const { return gain_; }
  const Eigen::MatrixXd& riccati() const { return riccati_; }
  const BeliefDynamics& dynamics() const { return dynamics_; }
  const InputProjector& projector() const { return projector_; }

 /// States named in the noise expressions (W(m) depends on no other).
  const std::vector<int>& noise_variables() const { return noise_variables_; }

 private:
  BeliefDynamics dynamics_;
  InputProjector projector_;
  Eigen::MatrixXd Q_, R_, riccati_, gain_;
  std::vector<int> noise_variables_;  // states named in the noise expressions
  mutable Eigen::VectorXd error_, reference_;  // scratch of SteerLqr (one thread at a time)
  // SteerLqr keeps each step's mean in the state bounds where the input bounds allow:
  // KeepInStateBounds moves the projected input onto the violated rows of A m + B u.
  void KeepInStateBounds(const Eigen::VectorXd& mean, Eigen::VectorXd* u) const;
  Eigen::VectorXd state_lower_, state_upper_;
  bool keep_in_state_bounds_ = false;
  mutable Eigen::VectorXd drift_, next_;  // scratch of KeepInStateBounds (one thread at a time)
};

}  // namespace idprtl
