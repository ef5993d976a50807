#include "control/noise_margin.h"

#include <memory>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include "control/quadrature.h"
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
  three_point_ = !chance.expected_noise();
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
    const std::vector<std::string>& texts = noise_.expressions();
    for (const std::string& e : texts) shapes_.push_back(IntervalExpression::Parse(e, problem.system.state_names));
    for (size_t e = 0; e < texts.size(); ++e)
      distinct_.push_back(static_cast<int>(std::find(texts.begin(), texts.end(), texts[e]) - texts.begin()));
  }
}

Eigen::MatrixXd NoiseMargin::Initial(const Eigen::MatrixXd& S0) const {
  Eigen::MatrixXd Sigma = Eigen::MatrixXd::Zero(n_, 2 * n_);
  Sigma.leftCols(n_) = S0;
  return Sigma;
}

namespace {

constexpr double kBoxSigmas = 6.0;          // the box the shapes are taken over: m +- 6 sd
constexpr double kVariateSigmas = 2.5;      // a control variate needs its branch on m +- 2.5 sd
constexpr double kAgreement = 0.01;         // two rules agree: |a - b| <= 1% of the larger
// Quasi-Monte Carlo estimates at N and 2N agree: within 0.25%. Their error is not the gap
// between them (measured on the quadrotor's capped field: at 1%, 42 of 676 (mean, sd) ended
// 1-6.5% off a fine grid; at 0.25%, see docs/closed_loop.md).
constexpr double kHaltonAgreement = 0.0025;
constexpr long kMaxTensorPoints = 4096;     // the largest tensor Gauss-Hermite rule
constexpr long kFirstHalton = 64, kMaxHalton = 16384;
// The memo of ExpectedNoise holds at most this many results (then starts over): about 8 MB.
constexpr size_t kMemoEntries = size_t{1} << 16;

struct NotAVariance {};

bool Agree(double a, double b, double tolerance = kAgreement) {
  return std::abs(a - b) <= tolerance * std::max(std::abs(a), std::abs(b));
}

long Power(int q, int k) {
  long out = 1;
  for (int i = 0; i < k; ++i) out = out > kMaxTensorPoints ? out : out * q;
  return out;
}

}  // namespace

void NoiseMargin::AddPoint(const Eigen::VectorXd& mean, const Eigen::Ref<const Eigen::VectorXd>& z,
                           double weight) const {
  x_ = mean;
  dx_.noalias() = L_ * z;
  for (size_t i = 0; i < used_.size(); ++i) x_(used_[i]) += dx_(static_cast<Eigen::Index>(i));
  noise_.Evaluate(x_, &Wx_);
  acc_ += weight * Wx_;
  ++counts_.points;
}

void NoiseMargin::TensorGaussHermite(const Eigen::VectorXd& mean, int q) const {
  const int k = static_cast<int>(used_.size());
  const HermiteRule& rule = GaussHermite(q);
  acc_.setZero(p_, p_);
  z_.setZero(k);
  const long count = Power(q, k);
  for (long c = 0; c < count; ++c) {
    double weight = 1.0;
    long r = c;
    for (int i = 0; i < k; ++i, r /= q) {
      const int digit = static_cast<int>(r % q);
      z_(i) = rule.nodes[digit];
      weight *= rule.weights[digit];
    }
    AddPoint(mean, z_, weight);
  }
}

void NoiseMargin::SigmaPoints(const Eigen::VectorXd& mean) const {
  // 2k + 1 points: +- sqrt(3) along each axis (1/6 each) and the centre with the rest of the
  // mass, 1 - k/3 (negative for k > 3; exact for polynomials of degree <= 3).
  const int k = static_cast<int>(used_.size());
  const double node = std::sqrt(3.0);
  acc_.setZero(p_, p_);
  z_.setZero(k);
  AddPoint(mean, z_, 1.0 - k / 3.0);
  for (int i = 0; i < k; ++i) {
    for (double sign : {-1.0, 1.0}) {
      z_.setZero();
      z_(i) = sign * node;
      AddPoint(mean, z_, 1.0 / 6.0);
    }
  }
}

void NoiseMargin::ExpectedNoiseGaussHermite(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P, int q,
                                            Eigen::MatrixXd* W) const {
  noise_.Evaluate(mean, W);
  const int k = static_cast<int>(used_.size());
  if (k == 0) return;
  Pu_.resize(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) Pu_(i, j) = P(used_[i], used_[j]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pu_);
  L_ = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const HermiteRule& rule = GaussHermite(q);
  acc_.setZero(p_, p_);
  z_.setZero(k);
  try {
    long count = 1;
    for (int i = 0; i < k; ++i) count *= q;
    for (long c = 0; c < count; ++c) {
      double weight = 1.0;
      long r = c;
      for (int i = 0; i < k; ++i, r /= q) {
        z_(i) = rule.nodes[r % q];
        weight *= rule.weights[r % q];
      }
      AddPoint(mean, z_, weight);
    }
  } catch (const SpecError&) {
    return;
  }
  *W = W->cwiseMax(acc_);
}

// points_ (n_ x count, column-major): column c is the mean with the used variables moved to
// mean_u + L z, z = next(c), dx = L z exactly as AddPoint takes it.
template <typename Next>
void NoiseMargin::FillPoints(long count, const Eigen::VectorXd& mean, const Next& next) const {
  const int k = static_cast<int>(used_.size());
  points_.resize(static_cast<size_t>(count) * n_);
  for (long c = 0; c < count; ++c) {
    dx_.noalias() = L_ * next(c);
    double* col = points_.data() + static_cast<size_t>(c) * n_;
    std::copy(mean.data(), mean.data() + n_, col);
    for (int i = 0; i < k; ++i) col[used_[i]] = mean(used_[i]) + dx_(i);
  }
}

// Quasi-Monte Carlo for the entries of kind 2, into est_: N doubled until N and 2N agree for
// every such entry. Where the expression's branch at the mean is a polynomial, the same points
// also give E[P] + mean(W - P), P that branch and E[P] exact by Gauss-Hermite (a control
// variate: W - P vanishes wherever the branch holds, so a kink far out in the tails, which
// plain points resolve slowly against a quartic's heavy tails, costs few points). It is used
// only where that branch holds over m +- 4 sd (the mass beyond is below 1e-4 per variable);
// an entry
// settles when either estimate agrees between N and 2N, the control-variate one first.
void NoiseMargin::HaltonExpectation(const Eigen::VectorXd& mean, const std::vector<int>& kind) const {
  const int k = static_cast<int>(used_.size());
  z_.resize(k);
  bool direct = true;
  for (int e = 0; e < p_; ++e) direct = direct && (kind[e] != 2 || shapes_[e].has_value());
  // The control variates: E[P] per distinct entry (NaN: none).
  cv_.setConstant(p_, std::numeric_limits<double>::quiet_NaN());
  choices_.resize(p_);
  ref_.assign(mean.data(), mean.data() + n_);
  point_ = ref_;
  if (direct) {
    for (int i = 0; i < k; ++i) {
      const double half = kVariateSigmas * std::sqrt(std::max(0.0, Pu_(i, i)));
      box_[used_[i]] = {mean(used_[i]) - half, mean(used_[i]) + half, false};
    }
    for (int e = 0; e < p_; ++e) {
      if (kind[e] != 2 || distinct_[e] != e) continue;
      const ExpressionShape branch = shapes_[e]->ShapeOver(box_);
      const int q = branch.smooth && branch.degree >= 0 ? ExactGaussHermiteOrder(branch.degree) : 0;
      if (q == 0 || Power(q, k) > kMaxTensorPoints) continue;
      const HermiteRule& rule = GaussHermite(q);
      const long count = Power(q, k);
      weights_.resize(count);
      FillPoints(count, mean, [&](long c) -> const Eigen::VectorXd& {
        double weight = 1.0;
        long r = c;
        for (int i = 0; i < k; ++i, r /= q) {
          z_(i) = rule.nodes[r % q];
          weight *= rule.weights[r % q];
        }
        weights_[c] = weight;
        return z_;
      });
      // The branch at the mean, at every node (EvaluateOnBranch(x, ref) is the branch part of
      // EvaluateWithBranch with these choices).
      shapes_[e]->BranchChoices(ref_, &choices_[e]);
      values_.resize(count), branch_.resize(count);
      shapes_[e]->EvaluateWithBranchPoints(points_.data(), n_, static_cast<int>(count), choices_[e], values_.data(),
                                          branch_.data(), &work_);
      double sum = 0.0;
      for (long c = 0; c < count; ++c) sum += weights_[c] * branch_[c];
      counts_.points += count;
      cv_(e) = sum;
    }
  }
  acc_.setZero(p_, p_);
  diff_.setZero(p_);
  prev_.setZero(p_);
  prev_cv_.setZero(p_);
  std::vector<int> settled(p_, 0);  // 0: not yet, 1: plain, 2: control variate
  long n = 0;
  bool all = false;
  for (long target = kFirstHalton; target <= kMaxHalton && !all; target *= 2) {
    if (halton_.cols() < target) {  // the points are the same in every call: kept
      const long from = halton_.cols();
      halton_.conservativeResize(k, target);
      for (long j = from; j < target; ++j) {
        HaltonNormal(j + 1, k, &fill_);
        for (int i = 0; i < k; ++i) halton_(i, j) = fill_[i];
      }
    }
    if (!direct) {
      for (; n < target; ++n) AddPoint(mean, halton_.col(n), 1.0);
    } else {
      // Each distinct expression once per point, by the interval module's point evaluation
      // (all new points at once: the same doubles, summed in the same order).
      const long from = n, count = target - n;
      FillPoints(count, mean, [&](long c) { return halton_.col(from + c); });
      values_.resize(count), branch_.resize(count);
      for (int e = 0; e < p_; ++e) {
        if (kind[e] != 2 || distinct_[e] != e) continue;
        const bool variate = !std::isnan(cv_(e));
        if (!variate) {
          shapes_[e]->EvaluatePoints(points_.data(), n_, static_cast<int>(count), values_.data(), &work_);
        } else {
          shapes_[e]->EvaluateWithBranchPoints(points_.data(), n_, static_cast<int>(count), choices_[e],
                                              values_.data(), branch_.data(), &work_);
        }
        for (long c = 0; c < count; ++c) {
          const double v = values_[c];
          if (!(v > 0) || !std::isfinite(v)) throw NotAVariance();
          if (variate) diff_(e) += v - branch_[c];
          acc_(e, e) += v;
        }
      }
      counts_.points += count;
      n = target;
    }
    all = true;
    for (int e = 0; e < p_; ++e) {
      if (kind[e] != 2 || settled[e]) continue;
      const int d = direct ? distinct_[e] : e;
      const double plain = acc_(d, d) / static_cast<double>(n);
      const double variate = std::isnan(cv_(d)) ? plain : cv_(d) + diff_(d) / static_cast<double>(n);
      if (target > kFirstHalton && Agree(variate, prev_cv_(e), kHaltonAgreement)) {
        settled[e] = 2, est_(e) = variate;
      } else if (target > kFirstHalton && Agree(plain, prev_(e), kHaltonAgreement)) {
        settled[e] = 1, est_(e) = plain;
      } else {
        est_(e) = plain;  // the last plain estimate, if none agrees by kMaxHalton
        all = false;
      }
      prev_(e) = plain, prev_cv_(e) = variate;
    }
  }
  if (!all) ++counts_.unsettled;
}

void NoiseMargin::ExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P,
                                Eigen::MatrixXd* W) const {
  const int k = static_cast<int>(used_.size());
  if (k == 0) {
    noise_.Evaluate(mean, W);
    return;
  }
  // The result is a function of the used variables' mean and covariance alone (the
  // expressions use no other variable; every rule below is deterministic): the same bits in,
  // the stored result out. A walk recomputes the same steps (the steering's stop test and the
  // walk, a vertex's runs and its loop closing, the verifier's laps): on the closed-loop
  // quadrotor about half of the calls repeat an earlier one exactly.
  memo_key_.resize(static_cast<size_t>(k + k * k) * sizeof(double));
  char* at = memo_key_.data();
  for (int i = 0; i < k; ++i, at += sizeof(double)) std::memcpy(at, &mean(used_[i]), sizeof(double));
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i, at += sizeof(double)) std::memcpy(at, &P(used_[i], used_[j]), sizeof(double));
  if (const auto hit = memo_.find(memo_key_); hit != memo_.end()) {
    ++counts_.reused;
    *W = hit->second;
    return;
  }
  ComputeExpectedNoise(mean, P, W);
  if (memo_.size() >= kMemoEntries) memo_.clear();
  memo_.emplace(memo_key_, *W);
}

void NoiseMargin::ComputeExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P,
                                       Eigen::MatrixXd* W) const {
  noise_.Evaluate(mean, W);
  const int k = static_cast<int>(used_.size());
  ++counts_.calls;
  // The marginal of the used variables, N(mean_u, P_u) = mean_u + L z, z ~ N(0, I).
  Pu_.resize(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) Pu_(i, j) = P(used_[i], used_[j]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pu_);
  L_ = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  if (three_point_) {
    // The search-side margin under nominal noise (a heuristic, never verified): the 3-point
    // rule of the first versions, cheap (the robust rule made the nominal quadrotor 1/5).
    try {
      if (k <= 4) TensorGaussHermite(mean, 3);
      else SigmaPoints(mean);
    } catch (const SpecError&) {
      return;
    }
    ++counts_.exact;
    *W = W->cwiseMax(acc_);
    return;
  }
  // Each entry's shape over the box m +- 6 sd: 0 = exact order known (poly_order), 1 = smooth,
  // raise the Gauss-Hermite order, 2 = quasi-Monte Carlo.
  box_.resize(n_);
  for (int s = 0; s < n_; ++s) box_[s] = {mean(s), mean(s), false};
  for (int i = 0; i < k; ++i) {
    const double half = kBoxSigmas * std::sqrt(std::max(0.0, Pu_(i, i)));
    box_[used_[i]] = {mean(used_[i]) - half, mean(used_[i]) + half, false};
  }
  std::vector<int> kind(p_, 2), order(p_, 0);
  for (int e = 0; e < p_; ++e) {
    if (e >= static_cast<int>(shapes_.size()) || !shapes_[e]) continue;
    const ExpressionShape shape = shapes_[e]->ShapeOver(box_);
    if (!shape.smooth) continue;
    if (shape.degree < 0) {
      kind[e] = k <= 4 ? 1 : 2;
      continue;
    }
    if (k > 4) {
      if (shape.degree <= 3) kind[e] = 0, order[e] = -1;  // the 2k + 1 points
      continue;
    }
    const int q = ExactGaussHermiteOrder(shape.degree);
    if (q > 0 && Power(q, k) <= kMaxTensorPoints) kind[e] = 0, order[e] = q;
  }
  est_.setZero(p_);
  try {
    // The sigma points for the low-degree entries with many variables.
    if (std::count(order.begin(), order.end(), -1) > 0) {
      SigmaPoints(mean);
      for (int e = 0; e < p_; ++e)
        if (order[e] == -1) est_(e) = acc_(e, e);
    }
    // The Gauss-Hermite orders, raised while an entry needs a higher one.
    std::vector<bool> settled(p_);
    for (int e = 0; e < p_; ++e) settled[e] = kind[e] == 2 || order[e] == -1;
    prev_.setZero(p_);
    bool first = true, raised = false;
    for (int q : GaussHermiteOrders()) {
      if (Power(q, k) > kMaxTensorPoints) break;
      bool needed = false, later = false;
      for (int e = 0; e < p_; ++e) {
        if (settled[e]) continue;
        needed = needed || kind[e] == 1 || order[e] == q;
        later = later || order[e] > q;
      }
      if (!needed && !later) break;
      if (!needed) continue;  // only polynomials of a higher degree are left
      TensorGaussHermite(mean, q);
      for (int e = 0; e < p_; ++e) {
        if (settled[e]) continue;
        const double value = acc_(e, e);
        if (kind[e] == 0 && order[e] == q) {
          est_(e) = value, settled[e] = true;
        } else if (kind[e] == 1) {
          if (!first) raised = true;
          if (!first && Agree(value, prev_(e))) est_(e) = value, settled[e] = true;
          prev_(e) = value;
        }
      }
      first = false;
    }
    bool halton = false;
    for (int e = 0; e < p_; ++e) {
      if (!settled[e]) kind[e] = 2;  // a smooth entry that did not settle within the budget
      halton = halton || kind[e] == 2;
    }
    if (raised) ++counts_.raised;
    if (!raised && !halton) ++counts_.exact;
    if (halton) {
      ++counts_.halton;
      HaltonExpectation(mean, kind);
    }
  } catch (const SpecError&) {
    return;  // a quadrature point where the expression is not a variance: no margin here
  } catch (const NotAVariance&) {
    return;
  }
  for (int e = 0; e < p_; ++e) (*W)(e, e) = std::max((*W)(e, e), est_(e));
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
