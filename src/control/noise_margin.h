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
// Under execution.noise: nominal (the margin is a search heuristic, never verified) E[W(x')]
// is the 3-point Gauss-Hermite rule below for polynomials (2k + 1 points past 4 variables).
// Under expected (the certificate) it is taken entry by entry with a rule chosen by the
// entry's shape over the box
// m +- 6 sd of the used state variables (IntervalExpression::ShapeOver; docs/closed_loop.md,
// "How E[W] is taken"): a polynomial there gets the Gauss-Hermite order that is exact for its
// degree (3 nodes per variable up to degree 5, the rule of the first versions); a smooth
// non-polynomial (exp, sqrt, ...) gets orders 3, 5, 9, ... until two agree within 1%; a kink
// (min, max, abs whose branch changes inside the box), an expression the interval evaluator
// does not parse, or a smooth one that did not settle gets quasi-Monte Carlo (Halton points)
// at N = 64, 128, ... until N and 2N agree within 0.25% (at most 16384 points; with a control
// variate where the branch at the mean is a polynomial, HaltonExpectation). The tensor rules
// are used up to 4096 points (k <= 4 variables with degree <= 5: 3^k); with more than 4
// variables a polynomial of degree <= 3 gets the 2k + 1 points m +- sqrt(3) sd along the
// principal axes and everything else quasi-Monte Carlo.
// ExpectedNoise keeps its results (per instance) and answers a call whose used variables' mean
// and covariance have the same bits as an earlier one's from them: the same doubles.
// Inactive (no margin at all, not even rounding) under mlo or with constant noise.

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "abstraction/interval_expr.h"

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

  /// W~ at a state distributed as N(mean, P): max(E[W], W(mean)) entry by entry (diagonal),
  /// E[W] by the rule the header comment describes. Results are kept (at most 65536, per
  /// instance) and returned again for the same bits of the used variables' mean and
  /// covariance: the same value the rule gives, without taking it again.
  void ExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P, Eigen::MatrixXd* W) const;
  /// The same with one fixed tensor Gauss-Hermite rule of order q for every entry (for tests:
  /// the rule of the first versions is q = 3).
  void ExpectedNoiseGaussHermite(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P, int q,
                                 Eigen::MatrixXd* W) const;

  /// What ExpectedNoise did, summed over its calls (for tests and measurements).
  struct RuleCounts {
    long calls = 0;       // calls with at least one used variable
    long exact = 0;       // every entry a polynomial with its exact order
    long raised = 0;      // some entry needed Gauss-Hermite orders raised to agreement
    long halton = 0;      // some entry needed quasi-Monte Carlo
    long unsettled = 0;   // quasi-Monte Carlo stopped at its largest N without agreement
    long points = 0;      // noise evaluations
    long reused = 0;      // calls answered from the kept results (not counted in `calls`)
  };
  const RuleCounts& counts() const { return counts_; }

 private:
  bool active_ = false;
  bool three_point_ = false;  // nominal noise: the margin keeps the 3-point rule (docs/closed_loop.md)
  int n_ = 0, p_ = 0;
  Eigen::MatrixXd A_, M_, C_, R_;
  NoiseModel noise_;
  std::vector<int> used_;  // state variables the noise expressions use
  std::vector<std::optional<IntervalExpression>> shapes_;  // per diagonal entry (nullopt: unparsed)
  std::vector<int> distinct_;  // per entry: the first entry with the same expression
  // E[W] on the tensor Gauss-Hermite rule of order q, into acc_ (p x p); points counted.
  void ComputeExpectedNoise(const Eigen::VectorXd& mean, const Eigen::MatrixXd& P, Eigen::MatrixXd* W) const;
  mutable std::string memo_key_;
  mutable std::unordered_map<std::string, Eigen::MatrixXd> memo_;
  void TensorGaussHermite(const Eigen::VectorXd& mean, int q) const;
  void SigmaPoints(const Eigen::VectorXd& mean) const;
  void HaltonExpectation(const Eigen::VectorXd& mean, const std::vector<int>& kind) const;
  void AddPoint(const Eigen::VectorXd& mean, const Eigen::Ref<const Eigen::VectorXd>& z, double weight) const;
  mutable RuleCounts counts_;
  mutable std::vector<Interval> box_;
  mutable Eigen::MatrixXd halton_;  // the Halton points mapped to N(0, I), k x (as many as used)
  mutable std::vector<double> point_, ref_, fill_;
  // The batch evaluation's points (n x count), weights, values and scratch.
  template <typename Next>
  void FillPoints(long count, const Eigen::VectorXd& mean, const Next& next) const;
  mutable std::vector<double> points_, weights_, values_, branch_, work_;
  mutable Eigen::VectorXd cv_, diff_, prev_cv_;
  mutable std::vector<std::vector<int>> choices_;  // per entry: its branch at the mean
  mutable Eigen::MatrixXd Wt_, Wx_, acc_, G_, T_, CG_, Sy_, Pu_, L_;
  mutable Eigen::VectorXd x_, z_, dx_, est_, prev_;
};

}  // namespace idprtl::internal
