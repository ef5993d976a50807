#pragma once
// Belief-LQR (B-LQR) steering after Platt, Tedrake, Kaelbling, Lozano-Perez 2010, "Belief space
// planning assuming maximum likelihood observations", and the paper's Propagate (Algorithm 3,
// lines 16-19): iterative LQR (iLQR) over the belief state x = (m, vech S) of the MLO belief
// dynamics (belief.h),
//
//   m' = A m + B u,   S' = Riccati(S, W(m'))    (W at the predicted mean m' = A m + B u),
//
// for the cost
//
//   J = sum_{k<T} (m_k - t)'Q(m_k - t) + (u_k - u_eq)'R(u_k - u_eq) + (m_T - t)'P(m_T - t)
//       + w_T tr S_T + w_r sum_{k=1..T} tr S_k,
//
// (t the target, u_eq its equilibrium input, P the DARE solution of the steering's Q and R, so
// with w_T = w_r = 0 and no active input bound the LQR run is the optimum). Internal to the
// search; not part of the public headers.
//
// Linearization. vech S is the n(n+1)/2 upper-triangle entries (row by row). With
// G = A S A' + Dist, K = G C'(C G C' + W(m'))^-1 and Phi = (I - K C) A, the belief step has
//
//   d m'      = A dm + B du,
//   d vech S' = D_S d vech S + J_W (A dm + B du),
//   D_S d vech S = vech(Phi dS Phi'),   J_W e_j = vech(K (dW/dm'_j) K'),
//
// exact except for dW/dm'_j, which is a central difference of the muParser expressions (muParser
// has no symbolic derivative) over the states named in them (zero for the others).
//
// Backward pass. The cost is linear in S, and iLQR drops the second derivatives of the dynamics,
// so the S-S and m-S blocks of the value Hessian are zero at every step: the pass carries the full
// value gradient over (m, vech S) -- its S part as the symmetric matrix Lambda with
// dJ = tr(Lambda dS), Lambda_k = w_r I + Phi_{k+1}' Lambda_{k+1} Phi_{k+1} -- and the Hessian
// over m only. The covariance therefore enters through the feed-forward terms (through J_W' on
// every step), and the feedback gains are the time-varying LQR gains of the mean.
//
// Forward pass. u_k = Proj(u_k^old + alpha k_k + K_k (m_k - m_k^old)) (Proj the L1-closest
// admissible input, so input bounds always hold), rolled out through the true belief dynamics;
// alpha = 1, 1/2, 1/4, ... until the true cost decreases and every mean stays within
// `max_shift` (infinity norm, a trust region) of the previous iterate. Iterated until a round
// improves J by less than `relative_tolerance` J, no step size is accepted, or `max_iterations`.

#include <Eigen/Dense>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/problem.h"
#include "idprtl/steering.h"

namespace idprtl::internal {

/// n (n + 1) / 2.
inline int VechSize(int n) { return n * (n + 1) / 2; }
/// The upper triangle of a symmetric matrix, row by row.
Eigen::VectorXd Vech(const Eigen::MatrixXd& S);
/// The symmetric matrix of a vech vector.
Eigen::MatrixXd Unvech(const Eigen::VectorXd& s, int n);

/// The Jacobians of the belief step (m, vech S), u -> (m', vech S') at (b, u):
/// Fx = [[A, 0], [J_W A, D_S]] ((n + N) x (n + N), N = VechSize(n)) and Fu = [[B], [J_W B]].
/// dW/dm' by central differences over `noise_variables` (see the file comment).
struct BeliefStepJacobian {
  Eigen::MatrixXd Fx, Fu;
};
BeliefStepJacobian LinearizeBeliefStep(const LinearSystem& system,
                                       const std::vector<int>& noise_variables, const Belief& b,
                                       const Eigen::VectorXd& u);

/// Cost weights of the belief-LQR beyond the steering's Q, R, P.
struct BeliefLqrWeights {
  double terminal_covariance = 50.0;  // w_T
  double running_covariance = 0.0;    // w_r
};

struct BeliefLqrOptions {
  int max_iterations = 5;
  double relative_tolerance = 1e-4;
  double max_shift = 0.5;  // trust region: largest change of a mean per round (state units)
  int max_halvings = 8;    // line search: alpha = 1, 1/2, ..., 2^-max_halvings
};

struct BeliefLqrResult {
  SteeringRun run;
  /// J of the start run, then of each accepted round (strictly decreasing).
  std::vector<double> costs;
  int rounds = 0;  // accepted rounds
};

/// iLQR over (m, vech S) for one BeliefSteering (its dynamics, projector, Q, R and P). Holds
/// scratch space: one instance per thread.
class BeliefLqr {
 public:
  BeliefLqr(const BeliefSteering& steering, const LqrWeights& weights);

  /// The cost J of `run` (see the file comment).
  double Cost(const SteeringRun& run, const Eigen::VectorXd& target,
              const Eigen::VectorXd& target_input, const BeliefLqrWeights& weights) const;

  /// dJ/du_k (k = 0..T-1) of the open-loop cost of `run` (inputs varied, the run re-simulated,
  /// no projection), by the adjoint recursion the backward pass uses (tr(K' Lambda K dW_j) and
  /// Lambda_k = w_r I + Phi_{k+1}' Lambda_{k+1} Phi_{k+1}).
  std::vector<Eigen::VectorXd> InputGradient(const SteeringRun& run, const Eigen::VectorXd& target,
                                             const Eigen::VectorXd& target_input,
                                             const BeliefLqrWeights& weights) const;

  /// iLQR from the start run `nominal` (typically SteerLqr's run of the same length, which
  /// starts at nominal.beliefs[0]). Returns `nominal` itself (costs of size 1) when the noise
  /// is constant or both covariance weights are 0.
  BeliefLqrResult Optimize(const Eigen::VectorXd& target, const Eigen::VectorXd& target_input,
                           const SteeringRun& nominal, const BeliefLqrWeights& weights,
                           const BeliefLqrOptions& options) const;

 private:
  const BeliefSteering* steering_;
  Eigen::MatrixXd Q_, R_;
  std::vector<int> noise_variables_;
};

}  // namespace idprtl::internal
