#include "idprtl/control.h"

#include "idprtl/covariance_tests.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "idprtl/belief.h"

namespace idprtl {

std::optional<Eigen::MatrixXd> SolveDiscreteRiccati(const Eigen::MatrixXd& A,
                                                    const Eigen::MatrixXd& B,
                                                    const Eigen::MatrixXd& Q,
                                                    const Eigen::MatrixXd& R, int max_iterations,
                                                    double tolerance) {
  const int n = static_cast<int>(A.rows());
  // Structured doubling (Chu, Fan, Lin 2005): A_k, G_k, H_k with H_k -> P.
  Eigen::MatrixXd Ak = A;
  Eigen::MatrixXd Gk = B * R.llt().solve(B.transpose());
  Eigen::MatrixXd Hk = Q;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WA = W.solve(Ak);  // (I + G H)^-1 A
    const Eigen::MatrixXd WG = W.solve(Gk);  // (I + G H)^-1 G
    Eigen::MatrixXd H_next = Hk + Ak.transpose() * Hk * WA;
    Eigen::MatrixXd G_next = Gk + Ak * WG * Ak.transpose();
    Eigen::MatrixXd A_next = Ak * WA;
    H_next = 0.5 * (H_next + H_next.transpose()).eval();
    G_next = 0.5 * (G_next + G_next.transpose()).eval();
    if (!H_next.allFinite()) return std::nullopt;
    const double change = (H_next - Hk).norm();
    Hk = std::move(H_next);
    Gk = std::move(G_next);
    Ak = std::move(A_next);
    if (change <= tolerance * std::max(1.0, Hk.norm())) return Hk;
  }
  return std::nullopt;
}

Eigen::MatrixXd LqrGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  return S.llt().solve(B.transpose() * P * A);
}

namespace {

double SpectralRadius(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

std::optional<LqrController> SolveLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(A, B, Q, R);
  if (!P) return std::nullopt;
  LqrController c;
  c.riccati = std::move(*P);
  c.gain = -LqrGain(A, B, R, c.riccati);
  c.closed_loop = A + B * c.gain;
  if (!c.gain.allFinite() || !(SpectralRadius(c.closed_loop) < 1.0 - 1e-12)) return std::nullopt;
  return c;
}

namespace {

// The Popov-Belevitch-Hautus pieces: for every eigenvalue lambda of A with |lambda| >= 1 - 1e-9,
// the singular values of [A - lambda I, B] (a mode the inputs cannot move has one near 0).
struct UnitCircleMode {
  std::complex<double> lambda;
  Eigen::VectorXd singular_values;
};
std::vector<UnitCircleMode> UnitCircleModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const int n = static_cast<int>(A.rows());
  std::vector<UnitCircleMode> modes;
  if (n == 0) return modes;
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(A.cast<std::complex<double>>(), false);
  for (int i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    if (std::abs(lambda) < 1.0 - 1e-9) continue;
    Eigen::MatrixXcd M(n, n + B.cols());
    M.leftCols(n) = A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n);
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    modes.push_back({lambda, Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()});
  }
  return modes;
}

}  // namespace

bool IsStabilizable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::string* why) {
  if (A.rows() == 0) return true;
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff() + B.cwiseAbs().maxCoeff());
  for (const UnitCircleMode& mode : UnitCircleModes(A, B)) {
    const std::complex<double> lambda = mode.lambda;
    if (mode.singular_values.minCoeff() <= 1e-9 * scale) {
      if (why) {
        std::ostringstream os;
        os.precision(6);
        os << "(A, B) is not stabilizable: the mode of A with eigenvalue ";
        if (std::abs(lambda.imag()) < 1e-12) os << lambda.real();
        else os << lambda.real() << (lambda.imag() < 0 ? " - " : " + ") << std::abs(lambda.imag()) << "i";
        os << " (|lambda| >= 1) cannot be moved by the inputs";
        *why = os.str();
      }
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// ChanceModel

ChanceModel::ChanceModel(const Problem& problem)
    : closed_loop_(problem.execution.closed_loop()),
      expected_noise_(problem.execution.expected_noise() && problem.system.noise.state_dependent()),
      A_(problem.system.A),
      R_(problem.system.disturbance),
      input_H_(problem.input_bounds.H),
      input_c_(problem.input_bounds.c),
      q_(ChanceQuantile(problem.eps)) {
  const int n = problem.system.n(), m = problem.system.m();
  gain_ = problem.execution.gain ? *problem.execution.gain : Eigen::MatrixXd::Zero(m, n);
  closed_loop_matrix_ = A_ + problem.system.B * gain_;
  HF_ = input_H_ * gain_;
}

void ChanceModel::EstimateStep(const Eigen::MatrixXd& D, const Eigen::MatrixXd& S,
                               const Eigen::MatrixXd& S_next, Eigen::MatrixXd* out) const {
  // D' = M D M' + A S A' + R - S_next (M = A + B F), symmetrized. The search calls this once
  // per propagated step: no heap allocation once the thread's workspaces and *out have their
  // size. *out may be D, S or S_next (the convex stage steps D in place).
  thread_local Eigen::MatrixXd t, aliased;
  const bool in_place = out == &D || out == &S || out == &S_next;
  Eigen::MatrixXd& next = in_place ? aliased : *out;
  t.noalias() = A_ * S;
  next.noalias() = t * A_.transpose();
  next += R_;
  next -= S_next;
  t.noalias() = closed_loop_matrix_ * D;
  next.noalias() += t * closed_loop_matrix_.transpose();
  const Eigen::Index n = next.rows();
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double v = 0.5 * (next(i, j) + next(j, i));
      next(i, j) = v;
      next(j, i) = v;
    }
  if (in_place) *out = next;
}

std::vector<Eigen::MatrixXd> ChanceModel::EstimateCovariances(
    const std::vector<Belief>& beliefs) const {
  std::vector<Eigen::MatrixXd> D;
  if (beliefs.empty()) return D;
  const Eigen::Index n = beliefs[0].covariance.rows();
  D.reserve(beliefs.size());
  D.push_back(Eigen::MatrixXd::Zero(n, n));
  for (size_t k = 0; k + 1 < beliefs.size(); ++k) {
    Eigen::MatrixXd next;
    EstimateStep(D.back(), beliefs[k].covariance, beliefs[k + 1].covariance, &next);
    D.push_back(std::move(next));
  }
  return D;
}

void ChanceModel::Covariance(const Eigen::MatrixXd& S, const Eigen::MatrixXd& D,
                             Eigen::MatrixXd* out) const {
  if (closed_loop_) out->noalias() = S + D;
  else *out = S;
}

Eigen::MatrixXd ChanceModel::Covariance(const Eigen::MatrixXd& S, const Eigen::MatrixXd& D) const {
  Eigen::MatrixXd out;
  Covariance(S, D, &out);
  return out;
}

Eigen::VectorXd ChanceModel::InputBackoff(const Eigen::MatrixXd& D) const {
  const Eigen::Index rows = input_H_.rows();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  if (!closed_loop_) return b;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const double var = HF_.row(r).dot(D * HF_.row(r).transpose());
    b(r) = q_ * std::sqrt(std::max(0.0, var));
  }
  return b;
}

double ChanceModel::InputMargin(const Eigen::VectorXd& u, const Eigen::MatrixXd& D,
                                int* row) const {
  const Eigen::VectorXd slack = input_c_ - input_H_ * u - InputBackoff(D);
  Eigen::Index r = 0;
  const double margin = slack.size() ? slack.minCoeff(&r) : 1e300;
  if (row) *row = static_cast<int>(r);
  return margin;
}

bool ChanceModel::InputsHold(const Eigen::VectorXd& u, const Eigen::MatrixXd& D, int* row,
                             double* violation) const {
  // Row by row, without temporaries: slack_r = c_r - H_r u - q sqrt(HF_r D HF_r').
  for (Eigen::Index r = 0; r < input_H_.rows(); ++r) {
    double slack = input_c_(r) - input_H_.row(r).dot(u);
    if (closed_loop_) {
      double var = 0.0;
      for (Eigen::Index j = 0; j < D.cols(); ++j) var += HF_(r, j) * D.col(j).dot(HF_.row(r));
      slack -= q_ * std::sqrt(std::max(0.0, var));
    }
    if (slack < -InputBounds::kTolerance * (1.0 + std::abs(input_c_(r)))) {
      if (row) *row = static_cast<int>(r);
      if (violation) *violation = -slack;
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Steering without a stabilizing solution

std::optional<Eigen::MatrixXd> SteeringRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                               const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                               double* discount) {
  if (discount) *discount = 1.0;
  if (std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(A, B, Q, R)) return P;
  // Not stabilizable (a mode of |lambda| >= 1 the inputs cannot move, e.g. a state that is
  // never controlled): the discounted problem, sum gamma^2k (x'Qx + u'Ru), is the standard one
  // for (gamma A, gamma B), and with gamma |lambda| < 1 for the modes it cannot move it has a
  // stabilizing solution. Its gain steers what the inputs can steer; the rest drifts as it must.
  double worst = 1.0;  // the largest |lambda| of a mode the inputs cannot move
  for (const UnitCircleMode& mode : UnitCircleModes(A, B)) {
    const double largest = mode.singular_values.maxCoeff();
    if (mode.singular_values.minCoeff() <= 1e-8 * std::max(largest, 1e-300))
      worst = std::max(worst, std::abs(mode.lambda));
  }
  for (double gamma = 0.999 / worst; gamma > 1e-3; gamma *= 0.5) {
    if (std::optional<Eigen::MatrixXd> P = SolveDiscreteRiccati(gamma * A, gamma * B, Q, R)) {
      if (discount) *discount = gamma;
      return P;
    }
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Laps

bool LapStartsNoLessCertain(const Eigen::MatrixXd& S_l, const Eigen::MatrixXd& S_H) {
  // Scale-free (spec-format.md): on both matrices scaled by sqrt(max(S_l,ii, S_H,ii)), so that
  // an unmeasured state of variance 1e12 cannot hide a small one that grows.
  return PsdOrderScaled(S_l, S_H, 1e-12);
}

std::vector<Eigen::MatrixXd> BoundedCorrections(const BeliefDynamics& dynamics,
                                              const std::vector<Belief>& beliefs, int l) {
  // Later laps have G_j <= G_1 = A S_1 A' + R, and their correction covariance
  // G C'(C G C' + W)^-1 C G is at most G and at most G C'W^-1 C G <= |C'W^-1 C| |G| G.
  const LinearSystem& sys = dynamics.system();
  const int H = static_cast<int>(beliefs.size()) - 1;
  std::vector<Eigen::MatrixXd> drive(H);
  auto largest = [](const Eigen::MatrixXd& M) {
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()),
                                                          Eigen::EigenvaluesOnly)
        .eigenvalues()
        .cwiseAbs()
        .maxCoeff();
  };
  for (int k = l; k < H; ++k) {
    const Eigen::MatrixXd G =
        sys.A * beliefs[k].covariance * sys.A.transpose() + sys.disturbance;
    const Eigen::VectorXd& next_mean = k + 1 < H ? beliefs[k + 1].mean : beliefs[l].mean;
    const Eigen::MatrixXd W = sys.noise.Evaluate(next_mean);
    const Eigen::MatrixXd M = sys.C.transpose() * W.llt().solve(sys.C);
    drive[k] = std::min(1.0, largest(M) * largest(G)) * G;
  }
  return drive;
}

LapUnrolling UnrollLaps(const ChanceModel& chance, const BeliefDynamics& dynamics,
                        const std::vector<Belief>& beliefs,
                        const std::vector<Eigen::MatrixXd>& estimates, int l,
                        const LapOptions& options,
                        const std::function<bool(const LapPosition&)>& visit,
                        const std::function<bool()>& stop) {
  LapUnrolling out;
  const int H = static_cast<int>(beliefs.size()) - 1;
  const bool closed = chance.closed_loop();
  const bool rule = options.use_lap_rule && !options.step &&
                    LapStartsNoLessCertain(beliefs[l].covariance, beliefs[H].covariance);
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(beliefs[l].covariance.rows(),
                                                     beliefs[l].covariance.cols());
  auto estimate = [&](int k) -> const Eigen::MatrixXd& {
    return estimates.empty() ? zero : estimates[k];
  };
  LapPosition at;
  Eigen::MatrixXd sum;
  auto Visit = [&](int step, int lap, bool bound, const Eigen::MatrixXd& S,
                   const Eigen::MatrixXd& D) {
    at.step = step;
    at.lap = lap;
    at.bound = bound;
    at.mean = &beliefs[step].mean;
    at.covariance = &S;
    at.estimate = &D;
    chance.Covariance(S, D, &sum);
    at.chance = &sum;
    return visit(at);
  };
  // Lap 1: the plan's own beliefs.
  for (int k = l; k < H; ++k) {
    if (!Visit(k, 1, false, beliefs[k].covariance, estimate(k))) {
      out.rule = LapUnrolling::Rule::kStopped;
      out.laps = 1;
      return out;
    }
  }
  out.laps = 1;
  auto converged = [&](const Eigen::MatrixXd& S_end, const Eigen::MatrixXd& S_start,
                       const Eigen::MatrixXd& D_end, const Eigen::MatrixXd& D_start) {
    // Scale-free (covariance_tests.h): every entry against its own scale.
    if (ScaledChange(S_end, S_start) >= options.convergence_tolerance) return false;
    return !closed || ScaledChange(D_end, D_start) < options.convergence_tolerance;
  };
  if (rule && !closed) {
    out.rule = LapUnrolling::Rule::kFirstLap;
    out.repeating_lap = 1;
    return out;
  }
  if (converged(beliefs[H].covariance, beliefs[l].covariance, estimate(H), estimate(l))) {
    out.rule = LapUnrolling::Rule::kConverged;
    out.repeating_lap = 1;
    return out;
  }
  if (rule) {
    // Bounded laps: S_1[k] + Dbar[k] (see BoundedCorrections).
    const Eigen::MatrixXd& Acl = chance.closed_loop_matrix();
    const std::vector<Eigen::MatrixXd> drive = BoundedCorrections(dynamics, beliefs, l);
    Eigen::MatrixXd D = estimate(H);
    for (int lap = 2; lap <= options.max_laps; ++lap) {
      if ((lap & 15) == 0 && stop && stop()) {
        out.rule = LapUnrolling::Rule::kStopped;
        return out;
      }
      const Eigen::MatrixXd D_start = D;
      for (int k = l; k < H; ++k) {
        if (!Visit(k, lap, true, beliefs[k].covariance, D)) {
          out.rule = LapUnrolling::Rule::kStopped;
          out.laps = lap;
          return out;
        }
        Eigen::MatrixXd next = Acl * D * Acl.transpose() + drive[k];
        D = 0.5 * (next + next.transpose());
      }
      out.laps = lap;
      if (ScaledChange(D, D_start) < options.convergence_tolerance) {
        out.rule = LapUnrolling::Rule::kBoundedLaps;
        out.repeating_lap = lap;
        return out;
      }
    }
    out.rule = LapUnrolling::Rule::kNotConverged;
    return out;
  }
  // Exact laps.
  Eigen::MatrixXd S = beliefs[H].covariance, D = estimate(H), S2, D2;
  for (int lap = 2; lap <= options.max_laps; ++lap) {
    if ((lap & 15) == 0 && stop && stop()) {
      out.rule = LapUnrolling::Rule::kStopped;
      return out;
    }
    const Eigen::MatrixXd S_start = S, D_start = D;
    for (int k = l; k < H; ++k) {
      if (!Visit(k, lap, false, S, D)) {
        out.rule = LapUnrolling::Rule::kStopped;
        out.laps = lap;
        return out;
      }
      const Eigen::VectorXd& next_mean = k + 1 < H ? beliefs[k + 1].mean : beliefs[l].mean;
      if (options.step) {
        options.step(S, D, next_mean, &S2, &D2);
      } else {
        dynamics.CovarianceStep(S, next_mean, &S2);
        if (closed) chance.EstimateStep(D, S, S2, &D2);
        else D2 = zero;
      }
      S.swap(S2);
      D.swap(D2);
    }
    out.laps = lap;
    if (converged(S, S_start, D, D_start)) {
      out.rule = LapUnrolling::Rule::kConverged;
      out.repeating_lap = lap;
      return out;
    }
  }
  out.rule = LapUnrolling::Rule::kNotConverged;
  return out;
}

}  // namespace idprtl
