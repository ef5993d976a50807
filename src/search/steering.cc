#include "idprtl/steering.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "common/lp.h"

namespace idprtl {

// ---------------------------------------------------------------------------------------------
// InputProjector

InputProjector::InputProjector(const InputBounds& bounds) : bounds_(bounds) {
  const int m = static_cast<int>(bounds_.H.cols());
  if (bounds_.is_box) {
    center_ = 0.5 * (bounds_.lower + bounds_.upper);
    return;
  }
  // Chebyshev center: max r s.t. H_i u + ||H_i|| r <= c_i (variables [u; r]).
  const int rows = static_cast<int>(bounds_.H.rows());
  Eigen::MatrixXd A(rows, m + 1);
  A.leftCols(m) = bounds_.H;
  A.col(m) = bounds_.H.rowwise().norm();
  Eigen::VectorXd cost = Eigen::VectorXd::Zero(m + 1);
  cost(m) = -1.0;
  Eigen::VectorXd lower =
      Eigen::VectorXd::Constant(m + 1, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(m + 1, std::numeric_limits<double>::infinity());
  lower(m) = 0.0;
  upper(m) = 1e6;
  internal::LpResult r = internal::SolveLp(cost, A, bounds_.c, lower, upper);
  if (r.status != internal::LpStatus::kOptimal) {
    throw std::invalid_argument("input_bounds: no interior point found for the input polytope");
  }
  center_ = r.x.head(m);
}

Eigen::VectorXd InputProjector::Project(const Eigen::VectorXd& reference) const {
  if (bounds_.is_box) return reference.cwiseMax(bounds_.lower).cwiseMin(bounds_.upper);
  if ((bounds_.H * reference - bounds_.c).maxCoeff() <= 0.0) return reference;
  // min sum t  s.t.  u - t <= ref,  -u - t <= -ref,  H u <= c   (variables [u; t]).
  const int m = static_cast<int>(reference.size());
  const int rows = static_cast<int>(bounds_.H.rows());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * m + rows, 2 * m);
  Eigen::VectorXd b(2 * m + rows);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
  A.block(0, 0, m, m) = I;
  A.block(0, m, m, m) = -I;
  b.head(m) = reference;
  A.block(m, 0, m, m) = -I;
  A.block(m, m, m, m) = -I;
  b.segment(m, m) = -reference;
  A.block(2 * m, 0, rows, m) = bounds_.H;
  b.tail(rows) = bounds_.c;
  Eigen::VectorXd cost(2 * m);
  cost << Eigen::VectorXd::Zero(m), Eigen::VectorXd::Ones(m);
  Eigen::VectorXd lower(2 * m), upper(2 * m);
  lower << Eigen::VectorXd::Constant(m, -std::numeric_limits<double>::infinity()),
      Eigen::VectorXd::Zero(m);
  upper.setConstant(std::numeric_limits<double>::infinity());
  internal::LpResult r = internal::SolveLp(cost, A, b, lower, upper);
  if (r.status != internal::LpStatus::kOptimal) return center_;  // cannot happen: feasible
  Eigen::VectorXd u = r.x.head(m);
  // The simplex answer may stick out by its feasibility tolerance: pull it inwards.
  for (int attempt = 0; attempt < 60 && (bounds_.H * u - bounds_.c).maxCoeff() > 0.0; ++attempt) {
    const double shrink = 1e-12 * std::pow(4.0, attempt);
    u = center_ + (1.0 - std::min(1.0, shrink)) * (u - center_);
  }
  return u;
}

// ---------------------------------------------------------------------------------------------
// Minimum-norm steering

std::optional<std::vector<Eigen::VectorXd>> MinimumNormSteering(const Eigen::MatrixXd& A,
                                                                const Eigen::MatrixXd& B,
                                                                const Eigen::VectorXd& from,
                                                                const Eigen::VectorXd& to,
                                                                int steps) {
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  if (steps <= 0) return std::nullopt;
  // C = [A^{s-1} B, ..., A B, B]: m_s = A^s m_0 + C U with U = [u_0; ...; u_{s-1}].
  Eigen::MatrixXd C(n, steps * m);
  Eigen::MatrixXd power = B;
  for (int k = steps - 1; k >= 0; --k) {
    C.block(0, k * m, n, m) = power;
    power = A * power;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(C);
  auto simulate = [&](const Eigen::VectorXd& U) {
    Eigen::VectorXd x = from;
    for (int k = 0; k < steps; ++k) x = A * x + B * U.segment(k * m, m);
    return x;
  };
  Eigen::VectorXd U = Eigen::VectorXd::Zero(steps * m);
  // Solve and refine on the simulated residual: the plan's means are computed by stepping, so
  // this is the residual that counts.
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::VectorXd residual = to - simulate(U);
    U += cod.solve(residual);
  }
  const double error = (to - simulate(U)).norm();
  if (!(error <= 1e-10 * (1.0 + to.norm()))) return std::nullopt;
  std::vector<Eigen::VectorXd> inputs(steps);
  for (int k = 0; k < steps; ++k) inputs[k] = U.segment(k * m, m);
  return inputs;
}

// ---------------------------------------------------------------------------------------------
// EquilibriumSet

EquilibriumSet::EquilibriumSet(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  n_ = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  Eigen::MatrixXd M(n_, n_ + m);
  M.leftCols(n_) = A - Eigen::MatrixXd::Identity(n_, n_);
  M.rightCols(m) = B;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double threshold = 1e-10 * std::max(1.0, sv.size() > 0 ? sv(0) : 0.0);
  int rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i)
    if (sv(i) > threshold) ++rank;
  basis_ = svd.matrixV().rightCols(n_ + m - rank);
  if (basis_.cols() > 0) state_part_.compute(basis_.topRows(n_));
}

void EquilibriumSet::Nearest(const Eigen::VectorXd& x, Eigen::VectorXd* state,
                             Eigen::VectorXd* input) const {
  const int m = static_cast<int>(basis_.rows()) - n_;
  if (basis_.cols() == 0) {
    *state = Eigen::VectorXd::Zero(n_);
    *input = Eigen::VectorXd::Zero(m);
    return;
  }
  const Eigen::VectorXd alpha = state_part_.solve(x);
  *state = basis_.topRows(n_) * alpha;
  *input = basis_.bottomRows(m) * alpha;
}

// ---------------------------------------------------------------------------------------------
// BeliefSteering

namespace {

// States whose names occur as identifiers in the noise expressions (W can depend on no other).
std::vector<int> NoiseVariables(const LinearSystem& system) {
  std::set<std::string> identifiers;
  for (const std::string& e : system.noise.expressions()) {
    std::string token;
    for (size_t i = 0; i <= e.size(); ++i) {
      const char ch = i < e.size() ? e[i] : ' ';
      if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') {
        token += ch;
      } else {
        if (!token.empty()) identifiers.insert(token);
        token.clear();
      }
    }
  }
  std::vector<int> vars;
  for (int j = 0; j < system.n(); ++j)
    if (identifiers.count(system.state_names[j])) vars.push_back(j);
  return vars;
}

}  // namespace

BeliefSteering::BeliefSteering(const Problem& problem, const LqrWeights& weights)
    : dynamics_(problem), projector_(problem.input_bounds) {
  const LinearSystem& s = problem.system;
  Q_ = weights.state * Eigen::MatrixXd::Identity(s.n(), s.n());
  R_ = weights.input * Eigen::MatrixXd::Identity(s.m(), s.m());
  std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(s.A, s.B, Q_, R_);
  if (!P) {
    throw std::invalid_argument(
        "steering: the discrete Riccati equation has no solution ((A, B) not stabilizable?)");
  }
  riccati_ = *P;
  gain_ = LqrGain(s.A, s.B, R_, riccati_);
  noise_variables_ = NoiseVariables(s);
}

SteeringRun BeliefSteering::SteerLqr(const Belief& start, const Eigen::VectorXd& target,
                                     const Eigen::VectorXd& target_input, int steps) const {
  return SteerLqr(start, target, target_input, steps, [](const Belief&) { return false; });
}

SteeringRun BeliefSteering::SteerLqr(const Belief& start, const Eigen::VectorXd& target,
                                     const Eigen::VectorXd& target_input, int steps,
                                     const std::function<bool(const Belief&)>& stop) const {
  SteeringRun run;
  run.inputs.reserve(steps);
  run.beliefs.reserve(steps + 1);
  run.beliefs.push_back(start);
  for (int k = 0; k < steps; ++k) {
    const Belief& b = run.beliefs.back();
    error_ = b.mean - target;  // scratch: no temporaries in this loop but what the run keeps
    reference_ = target_input;
    reference_.noalias() -= gain_ * error_;
    run.inputs.push_back(projector_.Project(reference_));
    Belief next;
    dynamics_.Step(b, run.inputs.back(), &next);
    run.beliefs.push_back(std::move(next));
    if (stop(run.beliefs.back())) break;
  }
  return run;
}

void BeliefSteering::CovarianceGradients(const SteeringRun& nominal, double running_weight,
                                         std::vector<Eigen::VectorXd>* gradients) const {
  // Along the nominal run S_k = f(S_{k-1}, W(m_k)). At fixed W the update's derivative in the
  // prior is dS_k = Phi_k dS_{k-1} Phi_k' with Phi_k = (I - K_k C) A; in W it is
  // dS_k = K_k dW K_k'. The adjoint of J = tr S_T + running_weight * sum_k tr S_k is
  //   Lambda_T = (1 + running_weight) I,
  //   Lambda_k = running_weight I + Phi_{k+1}' Lambda_{k+1} Phi_{k+1},
  // so dJ/dm_k,j = sum_i (K_k' Lambda_k K_k)_ii dW_ii/dm_j (W diagonal when state dependent).
  const LinearSystem& s = dynamics_.system();
  const int n = s.n();
  const int steps = static_cast<int>(nominal.inputs.size());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  std::vector<Eigen::MatrixXd> gains(steps + 1), phis(steps + 1), jacobians(steps + 1);
  for (int k = 1; k <= steps; ++k) {
    const Eigen::VectorXd& m = nominal.beliefs[k].mean;
    const Eigen::MatrixXd G =
        s.A * nominal.beliefs[k - 1].covariance * s.A.transpose() + s.disturbance;
    const Eigen::MatrixXd innovation = s.C * G * s.C.transpose() + s.noise.Evaluate(m);
    gains[k] = innovation.llt().solve(s.C * G).transpose();  // K = G C' innovation^-1
    phis[k] = (I - gains[k] * s.C) * s.A;
    // dW_ii/dm_j for the states named in the noise expressions (central differences).
    jacobians[k] = Eigen::MatrixXd::Zero(s.p(), n);
    for (int j : noise_variables_) {
      const double h = 1e-6 * (1.0 + std::abs(m(j)));
      Eigen::VectorXd plus = m, minus = m;
      plus(j) += h;
      minus(j) -= h;
      jacobians[k].col(j) =
          (s.noise.Evaluate(plus).diagonal() - s.noise.Evaluate(minus).diagonal()) / (2.0 * h);
    }
  }
  gradients->assign(steps + 1, Eigen::VectorXd::Zero(n));
  Eigen::MatrixXd lambda = (1.0 + running_weight) * I;
  for (int k = steps; k >= 1; --k) {
    const Eigen::MatrixXd KtLK = gains[k].transpose() * lambda * gains[k];
    (*gradients)[k] = jacobians[k].transpose() * KtLK.diagonal();
    lambda = running_weight * I + phis[k].transpose() * lambda * phis[k];
  }
}

bool BeliefSteering::BeliefLqrCanChangeRun(double covariance_weight) const {
  return dynamics_.system().noise.state_dependent() && covariance_weight != 0.0;
}

SteeringRun BeliefSteering::SteerBeliefLqr(const Belief& start, const Eigen::VectorXd& target,
                                           const Eigen::VectorXd& target_input,
                                           const SteeringRun& nominal, double covariance_weight,
                                           double max_shift, double running_weight) const {
  const LinearSystem& s = dynamics_.system();
  const int steps = static_cast<int>(nominal.inputs.size());
  if (!BeliefLqrCanChangeRun(covariance_weight) || steps == 0) return nominal;
  const Eigen::MatrixXd& A = s.A;
  const Eigen::MatrixXd& B = s.B;
  // Linear cost terms q_k = (w / 2) dJ/dm_k (k = 1..T), each limited so that its pull
  // -Q^-1 q_k has length at most max_shift.
  const double q_limit = Q_(0, 0) * max_shift;
  std::vector<Eigen::VectorXd> gradients;
  CovarianceGradients(nominal, running_weight, &gradients);
  std::vector<Eigen::VectorXd> q(steps + 1, Eigen::VectorXd::Zero(s.n()));
  for (int k = 1; k <= steps; ++k) {
    Eigen::VectorXd g = 0.5 * covariance_weight * gradients[k];
    const double norm = g.norm();
    if (norm > q_limit) g *= q_limit / norm;
    q[k] = g;
  }
  // Error dynamics e = m - target: e' = A e + B v + d, v = u - u_eq, d = A target + B u_eq -
  // target. With terminal weight P (the DARE solution) the quadratic part stays P and the gain
  // stays F; only the affine terms vary:  v_k = -F e_k - f_k,  f_k = S^-1 B'(P d + p_{k+1}),
  //   p_k = q_k + F'R f_k + (A - BF)'(P (d - B f_k) + p_{k+1}),  p_T = q_T.
  const Eigen::VectorXd d = A * target + B * target_input - target;
  const Eigen::MatrixXd& P = riccati_;
  const Eigen::MatrixXd& F = gain_;
  const Eigen::LLT<Eigen::MatrixXd> S_llt(R_ + B.transpose() * P * B);
  const Eigen::MatrixXd closed = A - B * F;
  std::vector<Eigen::VectorXd> f(steps);
  Eigen::VectorXd p = q[steps];
  for (int k = steps - 1; k >= 0; --k) {
    f[k] = S_llt.solve(B.transpose() * (P * d + p));
    p = q[k] + F.transpose() * (R_ * f[k]) + closed.transpose() * (P * (d - B * f[k]) + p);
  }
  SteeringRun run;
  run.inputs.reserve(steps);
  run.beliefs.reserve(steps + 1);
  run.beliefs.push_back(start);
  for (int k = 0; k < steps; ++k) {
    const Belief& b = run.beliefs.back();
    run.inputs.push_back(projector_.Project(target_input - F * (b.mean - target) - f[k]));
    Belief next;
    dynamics_.Step(b, run.inputs.back(), &next);
    run.beliefs.push_back(std::move(next));
  }
  return run;
}

}  // namespace idprtl
