#include "idprtl/belief.h"

#include <boost/math/distributions/normal.hpp>
#include <algorithm>
#include <limits>
#include <cmath>
#include <cstring>

#include "idprtl/error.h"

namespace idprtl {

BeliefDynamics::BeliefDynamics(const Problem& problem) : BeliefDynamics(problem.system) {}
BeliefDynamics::BeliefDynamics(const LinearSystem& system) : system_(system) {
  if (system_.noise.state_dependent()) return;  // S' depends on the mean: nothing to reuse
  const std::size_t n = static_cast<std::size_t>(std::max(1, system_.n()));
  const std::size_t entry_bytes = 2 * n * n * sizeof(double);
  cache_capacity_ =
      std::clamp<std::size_t>(kCovarianceCacheBytes / entry_bytes, 1, kCovarianceCacheEntries);
}

namespace {

// A multiplicative hash over the 64-bit patterns of the entries (and the size).
std::uint64_t HashBits(const Eigen::MatrixXd& S) {
  std::uint64_t h =
      0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(S.rows() * 1000003 + S.cols());
  const double* data = S.data();
  for (Eigen::Index i = 0; i < S.size(); ++i) {
    std::uint64_t w;
    std::memcpy(&w, data + i, sizeof w);
    h = (h ^ w) * 0xBF58476D1CE4E5B9ull;
    h ^= h >> 31;
  }
  return h;
}

bool SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) ==
             0;
}

}  // namespace

int BeliefDynamics::FindCached(const Eigen::MatrixXd& S, std::uint64_t key) const {
  auto it = index_.find(key);
  if (it != index_.end())
    for (int i : it->second)
      if (SameBits(entries_[i].before, S)) return i;
  return -1;
}

int BeliefDynamics::AddCached(const Eigen::MatrixXd& S, std::uint64_t key,
                              const Eigen::VectorXd& next_mean) const {
  CachedStep entry{S, Eigen::MatrixXd(), -1};  // copy first: the caller's `out` may alias `S`
  ComputeCovarianceStep(S, next_mean, &entry.after);
  if (entries_.size() >= cache_capacity_) {  // full: start over
    entries_.clear();
    index_.clear();
    last_ = -1;
  }
  entries_.push_back(std::move(entry));
  const int i = static_cast<int>(entries_.size()) - 1;
  index_[key].push_back(i);
  return i;
}

void BeliefDynamics::CovarianceStep(const Eigen::MatrixXd& S, const Eigen::VectorXd& next_mean,
                                    Eigen::MatrixXd* out) const {
  if (cache_capacity_ == 0) {
    ComputeCovarianceStep(S, next_mean, out);
    return;
  }
  int found = -1;
  const int previous = last_;
  const bool continues = previous >= 0 && SameBits(entries_[previous].after, S);
  if (continues && entries_[previous].next >= 0) {
    found = entries_[previous].next;
  } else {
    const std::uint64_t key = HashBits(S);
    found = FindCached(S, key);
    if (found < 0) {
      const std::size_t size_before = entries_.size();
      found = AddCached(S, key, next_mean);
      if (entries_.size() <= size_before) {  // the cache started over: `previous` is gone
        last_ = found;
        *out = entries_[found].after;
        return;
      }
    }
    if (continues) entries_[previous].next = found;
  }
  last_ = found;
  *out = entries_[found].after;
}

void BeliefDynamics::ComputeCovarianceStep(const Eigen::MatrixXd& S,
                                           const Eigen::VectorXd& next_mean,
                                           Eigen::MatrixXd* out) const {
  const LinearSystem& s = system_;
  // Prediction G = A S A' + R.
  tmp_.noalias() = s.A * S;
  G_.noalias() = tmp_ * s.A.transpose();
  G_ += s.disturbance;
  // Innovation covariance C G C' + W(m'), factored by Cholesky; M = (C G C' + W)^-1 C G.
  s.noise.Evaluate(next_mean, &W_);
  CG_.noalias() = s.C * G_;
  // The innovation and its factor live in per-thread workspace: after the first step of a
  // size they allocate nothing (the arithmetic is that of a fresh Eigen::LLT, bit for bit).
  thread_local Eigen::MatrixXd innovation, symmetric;
  thread_local Eigen::LLT<Eigen::MatrixXd> llt;
  innovation = W_;
  innovation.noalias() += CG_ * s.C.transpose();
  symmetric = 0.5 * (innovation + innovation.transpose());
  llt.compute(symmetric);
  if (llt.info() != Eigen::Success) {
    // W is validated positive, so this only happens with non-finite numbers upstream.
    throw SpecError("belief", "", "innovation covariance is not positive definite");
  }
  M_ = CG_;
  llt.solveInPlace(M_);  // p x n, K' = M
  // Joseph form: (I - K C) G (I - K C)' + K W K'.
  const int n = s.n();
  IKC_.noalias() = -M_.transpose() * s.C;
  IKC_.diagonal().array() += 1.0;
  tmp_.noalias() = IKC_ * G_;
  out->noalias() = tmp_ * IKC_.transpose();
  tmp_.noalias() = M_.transpose() * W_;
  out->noalias() += tmp_ * M_;
  // Symmetrize.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double v = 0.5 * ((*out)(i, j) + (*out)(j, i));
      (*out)(i, j) = v;
      (*out)(j, i) = v;
    }
}

void BeliefDynamics::Step(const Belief& b, const Eigen::VectorXd& u, Belief* out) const {
  if (out == &b) {  // in place: the covariance step reads the old belief
    Eigen::VectorXd next(system_.n());  // the same arithmetic as below, bit for bit
    next.noalias() = system_.A * b.mean;
    next.noalias() += system_.B * u;
    Eigen::MatrixXd S;
    CovarianceStep(b.covariance, next, &S);
    out->mean = std::move(next);
    out->covariance = std::move(S);
    return;
  }
  // Straight into `out`, reusing its storage when it has the right size.
  out->mean.noalias() = system_.A * b.mean;
  out->mean.noalias() += system_.B * u;
  CovarianceStep(b.covariance, out->mean, &out->covariance);
}

Belief BeliefDynamics::Step(const Belief& b, const Eigen::VectorXd& u) const {
  Belief out;
  Step(b, u, &out);
  return out;
}

double LiteralMargin(const Atom& atom, bool negated, const Eigen::VectorXd& mean,
                     const Eigen::MatrixXd& covariance) {
  const double hm = atom.h.dot(mean);
  // h'S h over the nonzero entries of h (a box face has one), without a temporary vector:
  // this runs for every literal at every belief the search and the verifier look at.
  const Eigen::Index n = atom.h.size();
  double var = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double hi = atom.h(i);
    if (hi == 0.0) continue;
    double row = 0.0;
    for (Eigen::Index j = 0; j < n; ++j)
      if (atom.h(j) != 0.0) row += covariance(i, j) * atom.h(j);
    var += hi * row;
  }
  const double sd = std::sqrt(std::max(0.0, var));
  const double g = negated ? hm - atom.a : atom.a - hm;
  return g - atom.q * sd;
}

double ChanceQuantile(double eps) {
  boost::math::normal_distribution<double> normal(0.0, 1.0);
  return boost::math::quantile(boost::math::complement(normal, eps));
}

bool HoldsAtBelief(const Problem& problem, int node, const Belief& b) {
  return problem.formula.EvaluatePropositional(node, [&](const Literal& l) {
    return LiteralHolds(problem.atoms[l.atom], l.negated, b.mean, b.covariance);
  });
}

double RobustnessAtBelief(const Problem& problem, int node, const Belief& b) {
  const FormulaNode& n = problem.formula.node(node);
  switch (n.kind) {
    case NodeKind::kTrue: return std::numeric_limits<double>::infinity();
    case NodeKind::kLiteral: return LiteralMargin(problem.atoms[n.literal.atom], n.literal.negated, b.mean, b.covariance);
    case NodeKind::kAnd: return std::min(RobustnessAtBelief(problem, n.left, b), RobustnessAtBelief(problem, n.right, b));
    case NodeKind::kOr: return std::max(RobustnessAtBelief(problem, n.left, b), RobustnessAtBelief(problem, n.right, b));
    default: return -std::numeric_limits<double>::infinity();  // false (and temporal nodes)
  }
}

bool HoldsAtMean(const Problem& problem, int node, const Eigen::VectorXd& mean) {
  return problem.formula.EvaluatePropositional(node, [&](const Literal& l) {
    const Atom& a = problem.atoms[l.atom];
    const double hm = a.h.dot(mean);
    return l.negated ? hm - a.a > 0.0 : a.a - hm > 0.0;
  });
}

}  // namespace idprtl
