#include "search/belief_lqr.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idprtl::internal {

Eigen::VectorXd Vech(const Eigen::MatrixXd& S) {
  const int n = static_cast<int>(S.rows());
  Eigen::VectorXd s(VechSize(n));
  int r = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) s(r++) = S(i, j);
  return s;
}

Eigen::MatrixXd Unvech(const Eigen::VectorXd& s, int n) {
  Eigen::MatrixXd S(n, n);
  int r = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      S(i, j) = s(r);
      S(j, i) = s(r);
      ++r;
    }
  return S;
}

namespace {

// The pieces of one belief step's linearization at (S, m'): K, Phi = (I - K C) A and dW/dm'_j.
struct StepPieces {
  Eigen::MatrixXd K, Phi;
  std::vector<Eigen::MatrixXd> dW;  // one per noise variable (same order)
};

void ComputePieces(const LinearSystem& s, const std::vector<int>& noise_variables,
                   const Eigen::MatrixXd& S, const Eigen::VectorXd& next_mean, StepPieces* out) {
  const int n = s.n();
  const Eigen::MatrixXd G = s.A * S * s.A.transpose() + s.disturbance;
  const Eigen::MatrixXd CG = s.C * G;
  const Eigen::MatrixXd innovation = CG * s.C.transpose() + s.noise.Evaluate(next_mean);
  out->K = innovation.llt().solve(CG).transpose();  // G C' (C G C' + W)^-1
  out->Phi = (Eigen::MatrixXd::Identity(n, n) - out->K * s.C) * s.A;
  out->dW.resize(noise_variables.size());
  Eigen::VectorXd x = next_mean;
  Eigen::MatrixXd plus, minus;
  for (size_t v = 0; v < noise_variables.size(); ++v) {
    const int j = noise_variables[v];
    const double h = 1e-6 * (1.0 + std::abs(next_mean(j)));
    x(j) = next_mean(j) + h;
    s.noise.Evaluate(x, &plus);
    x(j) = next_mean(j) - h;
    s.noise.Evaluate(x, &minus);
    x(j) = next_mean(j);
    out->dW[v] = (plus - minus) / (2.0 * h);
  }
}

}  // namespace

BeliefStepJacobian LinearizeBeliefStep(const LinearSystem& system,
                                       const std::vector<int>& noise_variables, const Belief& b,
                                       const Eigen::VectorXd& u) {
  const int n = system.n();
  const int m = system.m();
  const int N = VechSize(n);
  const Eigen::VectorXd next_mean = system.A * b.mean + system.B * u;
  StepPieces pc;
  ComputePieces(system, noise_variables, b.covariance, next_mean, &pc);
  // J_W: n columns, vech(K dW_j K') for the noise variables, zero otherwise.
  Eigen::MatrixXd JW = Eigen::MatrixXd::Zero(N, n);
  for (size_t v = 0; v < noise_variables.size(); ++v)
    JW.col(noise_variables[v]) = Vech(pc.K * pc.dW[v] * pc.K.transpose());
  // D_S: column of vech entry (i, j) is vech(Phi E Phi'), E = e_i e_j' + e_j e_i' (i != j).
  Eigen::MatrixXd DS(N, N);
  int c = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const Eigen::MatrixXd E = pc.Phi.col(i) * pc.Phi.col(j).transpose();
      DS.col(c++) = Vech(i == j ? E : Eigen::MatrixXd(E + E.transpose()));
    }
  BeliefStepJacobian jac;
  jac.Fx = Eigen::MatrixXd::Zero(n + N, n + N);
  jac.Fx.topLeftCorner(n, n) = system.A;
  jac.Fx.bottomLeftCorner(N, n) = JW * system.A;
  jac.Fx.bottomRightCorner(N, N) = DS;
  jac.Fu.resize(n + N, m);
  jac.Fu.topRows(n) = system.B;
  jac.Fu.bottomRows(N) = JW * system.B;
  return jac;
}

BeliefLqr::BeliefLqr(const BeliefSteering& steering, const LqrWeights& weights)
    : steering_(&steering) {
  const LinearSystem& s = steering.dynamics().system();
  Q_ = weights.state * Eigen::MatrixXd::Identity(s.n(), s.n());
  R_ = weights.input * Eigen::MatrixXd::Identity(s.m(), s.m());
  noise_variables_ = steering.noise_variables();
}

double BeliefLqr::Cost(const SteeringRun& run, const Eigen::VectorXd& target,
                       const Eigen::VectorXd& target_input, const BeliefLqrWeights& weights) const {
  const int steps = static_cast<int>(run.inputs.size());
  double J = 0.0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd e = run.beliefs[k].mean - target;
    const Eigen::VectorXd v = run.inputs[k] - target_input;
    J += e.dot(Q_ * e) + v.dot(R_ * v);
    if (k >= 1) J += weights.running_covariance * run.beliefs[k].covariance.trace();
  }
  const Eigen::VectorXd e = run.beliefs[steps].mean - target;
  J += e.dot(steering_->riccati() * e) +
       (weights.terminal_covariance + (steps >= 1 ? weights.running_covariance : 0.0)) *
           run.beliefs[steps].covariance.trace();
  return J;
}

std::vector<Eigen::VectorXd> BeliefLqr::InputGradient(const SteeringRun& run,
                                                      const Eigen::VectorXd& target,
                                                      const Eigen::VectorXd& target_input,
                                                      const BeliefLqrWeights& weights) const {
  const LinearSystem& s = steering_->dynamics().system();
  const int n = s.n();
  const int steps = static_cast<int>(run.inputs.size());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  std::vector<Eigen::VectorXd> grad(steps);
  Eigen::VectorXd Vm = 2.0 * steering_->riccati() * (run.beliefs[steps].mean - target);
  Eigen::MatrixXd Lambda = (weights.terminal_covariance + weights.running_covariance) * I;
  StepPieces pc;
  for (int k = steps - 1; k >= 0; --k) {
    ComputePieces(s, noise_variables_, run.beliefs[k].covariance, run.beliefs[k + 1].mean, &pc);
    Eigen::VectorXd g = Vm;
    const Eigen::MatrixXd KLK = pc.K.transpose() * Lambda * pc.K;
    for (size_t v = 0; v < noise_variables_.size(); ++v)
      g(noise_variables_[v]) += (KLK.array() * pc.dW[v].array()).sum();
    grad[k] = 2.0 * R_ * (run.inputs[k] - target_input) + s.B.transpose() * g;
    Vm = 2.0 * Q_ * (run.beliefs[k].mean - target) + s.A.transpose() * g;
    Lambda = weights.running_covariance * I + pc.Phi.transpose() * Lambda * pc.Phi;
  }
  return grad;
}

BeliefLqrResult BeliefLqr::Optimize(const Eigen::VectorXd& target,
                                    const Eigen::VectorXd& target_input, const SteeringRun& nominal,
                                    const BeliefLqrWeights& weights,
                                    const BeliefLqrOptions& options) const {
  const BeliefDynamics& dynamics = steering_->dynamics();
  const LinearSystem& s = dynamics.system();
  const int n = s.n();
  const int steps = static_cast<int>(nominal.inputs.size());
  BeliefLqrResult result;
  result.run = nominal;
  result.costs.push_back(Cost(nominal, target, target_input, weights));
  if (steps == 0 || !s.noise.state_dependent() ||
      (weights.terminal_covariance == 0.0 && weights.running_covariance == 0.0))
    return result;
  const Eigen::MatrixXd& A = s.A;
  const Eigen::MatrixXd& B = s.B;
  const Eigen::MatrixXd& P = steering_->riccati();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const InputProjector& projector = steering_->projector();

  std::vector<StepPieces> pieces(steps + 1);  // pieces[k]: the step into belief k
  std::vector<Eigen::VectorXd> ff(steps);     // feed-forward k_k
  std::vector<Eigen::MatrixXd> fb(steps);     // feedback K_k (on the mean)
  SteeringRun candidate;
  for (int round = 0; round < options.max_iterations; ++round) {
    const SteeringRun& cur = result.run;
    for (int k = 1; k <= steps; ++k)
      ComputePieces(s, noise_variables_, cur.beliefs[k - 1].covariance, cur.beliefs[k].mean,
                    &pieces[k]);
    // Backward pass. V_m, V_mm: value gradient and Hessian in the mean at step k + 1; Lambda:
    // its covariance gradient (dJ = tr(Lambda dS)).
    Eigen::VectorXd Vm = 2.0 * P * (cur.beliefs[steps].mean - target);
    Eigen::MatrixXd Vmm = 2.0 * P;
    Eigen::MatrixXd Lambda = (weights.terminal_covariance + weights.running_covariance) * I;
    for (int k = steps - 1; k >= 0; --k) {
      const StepPieces& pc = pieces[k + 1];
      // Gradient of tr(Lambda S_{k+1}) in m_{k+1} (through W): tr(K' Lambda K dW_j).
      Eigen::VectorXd g = Vm;
      if (!noise_variables_.empty()) {
        const Eigen::MatrixXd KLK = pc.K.transpose() * Lambda * pc.K;
        for (size_t v = 0; v < noise_variables_.size(); ++v)
          g(noise_variables_[v]) += (KLK.array() * pc.dW[v].array()).sum();
      }
      const Eigen::VectorXd e = cur.beliefs[k].mean - target;
      const Eigen::VectorXd du = cur.inputs[k] - target_input;
      const Eigen::VectorXd Qm = 2.0 * Q_ * e + A.transpose() * g;
      const Eigen::VectorXd Qu = 2.0 * R_ * du + B.transpose() * g;
      const Eigen::MatrixXd VB = Vmm * B;
      const Eigen::MatrixXd Qmm = 2.0 * Q_ + A.transpose() * Vmm * A;
      const Eigen::MatrixXd Quu = 2.0 * R_ + B.transpose() * VB;
      const Eigen::MatrixXd Qum = VB.transpose() * A;
      const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (Quu + Quu.transpose()));
      ff[k] = -llt.solve(Qu);
      fb[k] = -llt.solve(Qum);
      Vm =
          Qm + fb[k].transpose() * (Quu * ff[k]) + fb[k].transpose() * Qu + Qum.transpose() * ff[k];
      Vmm =
          Qmm + fb[k].transpose() * Quu * fb[k] + fb[k].transpose() * Qum + Qum.transpose() * fb[k];
      Vmm = 0.5 * (Vmm + Vmm.transpose()).eval();
      Lambda = weights.running_covariance * I + pc.Phi.transpose() * Lambda * pc.Phi;
    }
    // Forward pass with line search and trust region.
    bool accepted = false;
    double alpha = 1.0;
    for (int h = 0; h <= options.max_halvings && !accepted; ++h, alpha *= 0.5) {
      candidate.inputs.clear();
      candidate.beliefs.assign(1, cur.beliefs[0]);
      bool inside = true;
      for (int k = 0; k < steps && inside; ++k) {
        const Belief& b = candidate.beliefs.back();
        candidate.inputs.push_back(projector.Project(cur.inputs[k] + alpha * ff[k] +
                                                     fb[k] * (b.mean - cur.beliefs[k].mean)));
        Belief next;
        dynamics.Step(b, candidate.inputs.back(), &next);
        inside =
            (next.mean - cur.beliefs[k + 1].mean).lpNorm<Eigen::Infinity>() <= options.max_shift;
        candidate.beliefs.push_back(std::move(next));
      }
      if (!inside) continue;
      const double J = Cost(candidate, target, target_input, weights);
      if (std::isfinite(J) && J < result.costs.back()) accepted = true;
      if (accepted) {
        const double improvement = result.costs.back() - J;
        result.costs.push_back(J);
        std::swap(result.run, candidate);
        ++result.rounds;
        if (improvement < options.relative_tolerance * std::abs(J)) return result;
      }
    }
    if (!accepted) break;
  }
  return result;
}

}  // namespace idprtl::internal
