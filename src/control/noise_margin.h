#pragma once
// The expected-noise recursion for closed-loop chances under state-dependent noise: the
// search-side noise margin (FeasibilitySearch::Options::noise_margin; docs/closed_loop.md,
// "The noise margin") and, under `execution.noise: expected`, the certificate itself (the
// verifier, plan files, simulate and the convex stage use it through control.h's
// ComputeExpectedNoiseCovariances and ExpectedNoiseLapStep; docs/closed_loop.md, "Expected
// noise"). The text below is the margin's, the contract's nominal-noise view:
//
// The contract certifies the atoms on N(m, S + D), with S and D computed with W at the nominal
// means. When the plan is flown the measurement noise is drawn at the true state
// x ~ N(m, S + D), and where W has a minimum at the nominal mean (a camera best at the
// inspected point) the true state sees a larger noise than W(m): the certified chances then
// fail in execution. The margin is a second covariance that the search requires the atoms
// (and the input back-offs) on as well: the contract's recursions for S and D run again with
// the noise taken as its expectation along the true state instead of at the nominal mean,
//
//   G~ = A S~ A' + R,   T = (A + B F) D~ (A + B F)' + G~   (= cov x[k+1] - m[k+1], as S + D),
//   W~ = max(E[W(x)], W(m[k+1])),  x ~ N(m[k+1], T)        (diagonal, entry by entry),
//   S~' = G~ - G~ C'(C G~ C' + W~)^-1 C G~,   D~' = (A + B F) D~ (A + B F)' + G~ - S~',
//
// and the atoms are checked on S~ + D~, the back-offs on D~. Measured on the closed-loop
// quadrotor (docs/closed_loop.md): this predicts the true-state sd of a Monte Carlo of the real
// execution (filter with W at its own prediction, noise at the true state) within about 2%
// along the pole descent, where S + D is 40% too small; an upper bound of W over a box
// m +- kappa sd (interval evaluation) is far too large there (kappa = 1: GPS noise at the
// pole, no plan). With W~ = W(m) the recursions are the contract's (S~ = S, D~ = D). The
// search checks the contract's covariances too, and VerifyPlan stays the final gate on the
// contract's semantics (the plan file holds S and D).
//
// E[W(x')] is taken by Gauss-Hermite quadrature (3 nodes per variable, tensor product over the
// state variables the noise expressions use, exact for polynomials of degree <= 5 in each;
// more than 4 such variables: the 2k + 1 points m +- sqrt(3) sd along the principal axes).
// Inactive (no margin at all, not even rounding) under mlo or with constant noise.

#include <Eigen/Dense>
#include <vector>

#include "idprtl/control.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

class NoiseMargin {
 public:
  /// Active iff `enabled`, the problem is closed_loop and its noise is state-dependent
  /// (`force`: active whenever enabled, for tests of the recursion with constant noise).
  NoiseMargin(const Problem& problem, const ChanceModel& chance, bool enabled, bool force = false);

  bool active() const { return active_; }
  int n() const { return n_; }

  /// The margin's state Sigma = [S~, D~] (n x 2n); Sigma[0] = [S0, 0].
  Eigen::MatrixXd Initial(const Eigen::MatrixXd& S0) const;
  /// Sigma[k+1] from Sigma[k] and the next nominal mean m[k+1]. `out` may alias Sigma. Not
  /// thread-safe (workspaces, the noise model's parsers): one instance per thread.
  void Step(const Eigen::MatrixXd& Sigma, const Eigen::VectorXd& next_mean, Eigen::MatrixXd* out) const;
  /// Sigma along the means of beliefs b[0..H].
  std::vector<Eigen::MatrixXd> Along(const std::vector<Belief>& beliefs) const;
  /// The S~ and D~ blocks of a run of Sigma (as ComputeExpectedNoiseCovariances returns them).
  ExpectedNoiseCovariances Split(const std::vector<Eigen::MatrixXd>& sigma) const;

  /// S~ + D~ (the atoms' covariance) and D~ (the input back-off's).
  Eigen::MatrixXd State(const Eigen::MatrixXd& Sigma) const { return Sigma.leftCols(n_) + Sigma.rightCols(n_); }
  auto Estimate(const Eigen::MatrixXd& Sigma) const { return Sigma.rightCols(n_); }

  /// W~ at a state distributed as N(mean, P): max(E[W], W(mean)) entry by entry (diagonal).
  void ExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P, Eigen::MatrixXd* W) const;

 private:
  bool active_ = false;
  int n_ = 0, p_ = 0;
  Eigen::MatrixXd A_, M_, C_, R_;
  NoiseModel noise_;
  std::vector<int> used_;  // state variables the noise expressions use
  mutable Eigen::MatrixXd Wt_, Wx_, acc_, G_, T_, CG_, Sy_, Pu_, L_;
  mutable Eigen::VectorXd x_;
};

}  // namespace idprtl::internal
