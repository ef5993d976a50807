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

EquilibriumSet::EquilibriumSet(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::VectorXd& state_scale, const Eigen::VectorXd& input_scale) {
  n_ = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  state_scale_ = state_scale.size() == n_ ? state_scale : Eigen::VectorXd::Ones(n_);
  input_scale_ = input_scale.size() == m ? input_scale : Eigen::VectorXd::Ones(m);
  // In the coordinates z = D_x x, v = D_u u: D_x (A - I) D_x^-1 z + D_x B D_u^-1 v = 0.
  Eigen::MatrixXd M(n_, n_ + m);
  M.leftCols(n_) = state_scale_.asDiagonal() * (A - Eigen::MatrixXd::Identity(n_, n_)) *
                   state_scale_.cwiseInverse().asDiagonal();
  M.rightCols(m) = state_scale_.asDiagonal() * B * input_scale_.cwiseInverse().asDiagonal();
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
  const Eigen::VectorXd alpha = state_part_.solve(state_scale_.cwiseProduct(x));
  *state = (basis_.topRows(n_) * alpha).cwiseQuotient(state_scale_);
  *input = (basis_.bottomRows(m) * alpha).cwiseQuotient(input_scale_);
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
  if (weights.state_scale.size() == s.n()) Q_.diagonal().array() *= weights.state_scale.array().square();
  if (weights.input_scale.size() == s.m()) R_.diagonal().array() *= weights.input_scale.array().square();
  // A spec that is not stabilizable is valid under `mlo` (spec-format.md, "Execution"): the
  // steering then uses the discounted LQR (control.h, SteeringRiccati).
  double gamma = 1.0;
  std::optional<Eigen::MatrixXd> P = SteeringRiccati(s.A, s.B, Q_, R_, &gamma);
  if (!P) {
    throw SteeringUnavailable(
        "the search's LQR steering has no gain for this spec (its discrete Riccati equation does not "
        "converge, even discounted; states whose units are too far apart for double arithmetic?)");
  }
  riccati_ = *P;
  gain_ = LqrGain(gamma * s.A, gamma * s.B, R_, riccati_);
  noise_variables_ = NoiseVariables(s);
  // The state bounds, pulled inwards by a hair (StateBounds::Contains accepts 1e-9 outside).
  state_lower_ = problem.state_bounds.lower;
  state_upper_ = problem.state_bounds.upper;
  for (int i = 0; i < state_lower_.size(); ++i) {
    if (std::isfinite(state_lower_(i))) state_lower_(i) += 1e-12 * (1.0 + std::abs(state_lower_(i)));
    if (std::isfinite(state_upper_(i))) state_upper_(i) -= 1e-12 * (1.0 + std::abs(state_upper_(i)));
    if (std::isfinite(state_lower_(i)) || std::isfinite(state_upper_(i))) keep_in_state_bounds_ = true;
  }
}

void BeliefSteering::KeepInStateBounds(const Eigen::VectorXd& mean, Eigen::VectorXd* u) const {
  const Eigen::MatrixXd& A = dynamics_.system().A;
  const Eigen::MatrixXd& B = dynamics_.system().B;
  Eigen::VectorXd& drift = drift_;
  Eigen::VectorXd& next = next_;
  drift.noalias() = A * mean;
  next = drift;
  next.noalias() += B * *u;
  const auto violation = [&](int i) {
    if (next(i) > state_upper_(i)) return next(i) - state_upper_(i);
    if (next(i) < state_lower_(i)) return next(i) - state_lower_(i);
    return 0.0;
  };
  // Alternating projections: onto each violated half-space {u : B_i u <= upper_i - (A m)_i}
  // (or >= lower), then back onto the input bounds. A few rounds; whatever remains is left to
  // the caller's checks (the step may still leave the bounds: no input keeps it inside).
  for (int round = 0; round < 4; ++round) {
    bool moved = false;
    for (int i = 0; i < next.size(); ++i) {
      const double v = violation(i);
      if (v == 0.0) continue;
      const double norm2 = B.row(i).squaredNorm();
      if (norm2 <= 0.0) continue;
      *u -= (v / norm2) * B.row(i).transpose();
      moved = true;
    }
    if (!moved) return;
    *u = projector_.Project(*u);
    next = drift;
    next.noalias() += B * *u;
  }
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
    if (keep_in_state_bounds_) KeepInStateBounds(b.mean, &run.inputs.back());
    Belief next;
    dynamics_.Step(b, run.inputs.back(), &next);
    run.beliefs.push_back(std::move(next));
    if (stop(run.beliefs.back())) break;
  }
  return run;
}

}  // namespace idprtl
