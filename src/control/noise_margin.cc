#include "control/noise_margin.h"

#include <memory>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "idprtl/error.h"

namespace idprtl::internal {
namespace {

// True iff `name` occurs in `text` as a whole identifier.
bool UsesName(const std::string& text, const std::string& name) {
  auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; };
  for (size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const bool before = at == 0 || !ident(text[at - 1]);
    const bool after = at + name.size() >= text.size() || !ident(text[at + name.size()]);
    if (before && after) return true;
  }
  return false;
}

}  // namespace

NoiseMargin::NoiseMargin(const Problem& problem, const ChanceModel& chance, bool enabled, bool force)
    : n_(problem.system.n()), p_(problem.system.p()), noise_(problem.system.noise) {
  active_ = enabled && chance.closed_loop() && (force || problem.system.noise.state_dependent());
  if (!active_) return;
  A_ = problem.system.A;
  M_ = chance.closed_loop_matrix();
  C_ = problem.system.C;
  R_ = problem.system.disturbance;
  if (noise_.state_dependent()) {
    for (int s = 0; s < n_; ++s) {
      bool used = false;
      for (const std::string& e : noise_.expressions()) used = used || UsesName(e, problem.system.state_names[s]);
      if (used) used_.push_back(s);
    }
  }
}

Eigen::MatrixXd NoiseMargin::Initial(const Eigen::MatrixXd& S0) const {
  Eigen::MatrixXd Sigma = Eigen::MatrixXd::Zero(n_, 2 * n_);
  Sigma.leftCols(n_) = S0;
  return Sigma;
}

void NoiseMargin::ExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P,
                                Eigen::MatrixXd* W) const {
  noise_.Evaluate(mean, W);
  const int k = static_cast<int>(used_.size());
  if (k == 0) return;
  // The marginal of the used variables, N(mean_u, P_u) = mean_u + L z, z ~ N(0, I).
  Pu_.resize(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) Pu_(i, j) = P(used_[i], used_[j]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pu_);
  L_ = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const double node = std::sqrt(3.0);
  acc_.setZero(p_, p_);
  auto add = [&](const Eigen::VectorXd& z, double weight) {
    x_ = mean;
    const Eigen::VectorXd dx = L_ * z;
    for (int i = 0; i < k; ++i) x_(used_[i]) += dx(i);
    noise_.Evaluate(x_, &Wx_);
    acc_ += weight * Wx_;
  };
  try {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(k);
    if (k <= 4) {
      // Tensor Gauss-Hermite: nodes -sqrt(3), 0, sqrt(3), weights 1/6, 2/3, 1/6.
      int count = 1;
      for (int i = 0; i < k; ++i) count *= 3;
      for (int c = 0; c < count; ++c) {
        double weight = 1.0;
        for (int i = 0, r = c; i < k; ++i, r /= 3) {
          const int digit = r % 3;
          z(i) = (digit - 1) * node;
          weight *= digit == 1 ? 2.0 / 3.0 : 1.0 / 6.0;
        }
        add(z, weight);
      }
    } else {
      // 2k + 1 points: +- sqrt(3) along each axis (1/6 each) and the centre with the rest of
      // the mass, 1 - k/3 (negative for k > 3; the expectation of a quadratic stays exact).
      add(z, 1.0 - k / 3.0);
      for (int i = 0; i < k; ++i) {
        for (double sign : {-1.0, 1.0}) {
          z.setZero();
          z(i) = sign * node;
          add(z, 1.0 / 6.0);
        }
      }
    }
  } catch (const SpecError&) {
    return;  // a quadrature point where the expression is not a variance: no margin here
  }
  *W = W->cwiseMax(acc_);
}

void NoiseMargin::Step(const Eigen::MatrixXd& Sigma, const Eigen::VectorXd& next_mean,
                       Eigen::MatrixXd* out) const {
  const int n = n_;
  const auto S = Sigma.leftCols(n);
  const auto D = Sigma.rightCols(n);
  G_.noalias() = A_ * S * A_.transpose();
  G_ += R_;
  T_.noalias() = M_ * D * M_.transpose();  // (A + B F) D~ (A + B F)'
  // W~ along the true state x ~ N(m', T + G~).
  ExpectedNoise(next_mean, T_ + G_, &Wt_);
  // S~' = G~ - G~ C'(C G~ C' + W~)^-1 C G~ (the Kalman update with W~), D~' = T + G~ - S~'.
  CG_.noalias() = C_ * G_;
  Sy_.noalias() = CG_ * C_.transpose();
  Sy_ += Wt_;
  const Eigen::MatrixXd correction = CG_.transpose() * Sy_.llt().solve(CG_);
  out->resize(n, 2 * n);
  out->leftCols(n) = G_ - correction;
  out->rightCols(n) = T_ + correction;
  out->leftCols(n) = 0.5 * (out->leftCols(n) + out->leftCols(n).transpose()).eval();
  out->rightCols(n) = 0.5 * (out->rightCols(n) + out->rightCols(n).transpose()).eval();
}

ExpectedNoiseCovariances NoiseMargin::Split(const std::vector<Eigen::MatrixXd>& sigma) const {
  ExpectedNoiseCovariances out;
  out.S.reserve(sigma.size());
  out.D.reserve(sigma.size());
  for (const Eigen::MatrixXd& s : sigma) {
    out.S.push_back(s.leftCols(n_));
    out.D.push_back(s.rightCols(n_));
  }
  return out;
}

std::vector<Eigen::MatrixXd> NoiseMargin::Along(const std::vector<Belief>& beliefs) const {
  std::vector<Eigen::MatrixXd> out;
  if (!active_ || beliefs.empty()) return out;
  out.resize(beliefs.size());
  out[0] = Initial(beliefs[0].covariance);
  for (size_t k = 0; k + 1 < beliefs.size(); ++k)
    Step(out[k], beliefs[k + 1].mean, &out[k + 1]);
  return out;
}

}  // namespace idprtl::internal

namespace idprtl {

ExpectedNoiseCovariances ComputeExpectedNoiseCovariances(const Problem& problem,
                                                         const std::vector<Belief>& beliefs) {
  ExpectedNoiseCovariances out;
  const ChanceModel chance(problem);
  if (!chance.expected_noise()) return out;
  const internal::NoiseMargin margin(problem, chance, true);
  return margin.Split(margin.Along(beliefs));
}

decltype(LapOptions::step) ExpectedNoiseLapStep(const Problem& problem) {
  const ChanceModel chance(problem);
  auto margin = std::make_shared<internal::NoiseMargin>(problem, chance, true);
  auto sigma = std::make_shared<Eigen::MatrixXd>();
  const int n = problem.system.n();
  return [margin, sigma, n](const Eigen::MatrixXd& S, const Eigen::MatrixXd& D, const Eigen::VectorXd& next_mean,
                            Eigen::MatrixXd* S_next, Eigen::MatrixXd* D_next) {
    sigma->resize(n, 2 * n);
    sigma->leftCols(n) = S;
    sigma->rightCols(n) = D;
    margin->Step(*sigma, next_mean, sigma.get());
    *S_next = sigma->leftCols(n);
    *D_next = sigma->rightCols(n);
  };
}

}  // namespace idprtl
