#pragma once
// Maximum-likelihood-observation (MLO) belief dynamics and chance-atom evaluation.
//
//   m' = A m + B u,  G = A S A' + R,  K = G C' (C G C' + W(m'))^-1,  S' = G - K C G
// (W evaluated at the predicted mean m', as the contract fixes it). The covariance update
// uses the Joseph form (I - K C) G (I - K C)' + K W K', solved by Cholesky, and symmetrized:
// algebraically equal, and it keeps S symmetric positive semidefinite in floating point.

#include <Eigen/Dense>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/problem.h"

namespace idprtl {

/// Steps beliefs of one Problem. Holds a copy of the system and reusable workspace, so an
/// instance must not be used from two threads at once (make one per thread). Copyable.
///
/// With constant measurement noise the covariance update does not depend on the mean, and
/// a search tree grown from one initial belief meets the same few covariances over and over
/// (one per depth). CovarianceStep then remembers its results, keyed by the exact bits of S:
/// a repeated S gets the bit-identical S' without the matrix work. The memory is bounded
/// (at most kCovarianceCacheEntries results and kCovarianceCacheBytes of matrices; the
/// cache starts over when it is full).
class BeliefDynamics {
 public:
  explicit BeliefDynamics(const Problem& problem);
  explicit BeliefDynamics(const LinearSystem& system);

  /// b' = f(b, u). `out` may alias `b`. Throws SpecError if W(m') is not positive definite.
  void Step(const Belief& b, const Eigen::VectorXd& u, Belief* out) const;
  Belief Step(const Belief& b, const Eigen::VectorXd& u) const;

  /// Covariance update alone, with the measurement taken at `next_mean`.
  void CovarianceStep(const Eigen::MatrixXd& S, const Eigen::VectorXd& next_mean,
                      Eigen::MatrixXd* out) const;

  const LinearSystem& system() const { return system_; }

  /// Most covariance results remembered (constant noise only), and most bytes they take.
  static constexpr std::size_t kCovarianceCacheEntries = 4096;
  static constexpr std::size_t kCovarianceCacheBytes = std::size_t{32} << 20;
  /// Results this instance remembers at most: 0 with state-dependent noise, otherwise
  /// min(kCovarianceCacheEntries, kCovarianceCacheBytes / (2 n^2 doubles)), at least 1.
  std::size_t covariance_cache_capacity() const { return cache_capacity_; }

 private:
  void ComputeCovarianceStep(const Eigen::MatrixXd& S, const Eigen::VectorXd& next_mean,
                             Eigen::MatrixXd* out) const;

  struct CachedStep {
    Eigen::MatrixXd before, after;
    int next = -1;  // the entry whose `before` is this `after`, once looked up
  };
  int FindCached(const Eigen::MatrixXd& S, std::uint64_t key) const;
  int AddCached(const Eigen::MatrixXd& S, std::uint64_t key, const Eigen::VectorXd& next_mean) const;

  LinearSystem system_;
  std::size_t cache_capacity_ = 0;  // entries; 0: no cache (state-dependent noise)
  mutable Eigen::MatrixXd W_, G_, CG_, M_, IKC_, tmp_;
  mutable std::vector<CachedStep> entries_;
  mutable std::unordered_map<std::uint64_t, std::vector<int>> index_;  // by hash of S
  // The entry of the last result: a run feeds each result back in, so the next lookup is
  // usually this entry's `next`, found without hashing.
  mutable int last_ = -1;
};

/// Margin of a literal at N(m, S): s (a - h'm) - q sqrt(h'S h), s = -1 for a negation.
/// The literal holds iff the margin is > 0.
double LiteralMargin(const Atom& atom, bool negated, const Eigen::VectorXd& mean,
                     const Eigen::MatrixXd& covariance);
inline bool LiteralHolds(const Atom& atom, bool negated, const Eigen::VectorXd& mean,
                         const Eigen::MatrixXd& covariance) {
  return LiteralMargin(atom, negated, mean, covariance) > 0.0;
}

/// q = Phi^-1(1 - eps) (Boost.Math). Requires 0 < eps < 1.
double ChanceQuantile(double eps);

/// Truth of a propositional formula node at a belief (literals evaluated on chance atoms).
bool HoldsAtBelief(const Problem& problem, int node, const Belief& b);
/// Robustness of a propositional node at a belief: a literal's margin (LiteralMargin), the
/// minimum over a conjunction, the maximum over a disjunction; +inf for true, -inf for false.
/// > 0 iff the node holds.
double RobustnessAtBelief(const Problem& problem, int node, const Belief& b);
/// Truth at a mean with zero covariance (the mean label of design/abstraction.md).
bool HoldsAtMean(const Problem& problem, int node, const Eigen::VectorXd& mean);

}  // namespace idprtl
