#pragma once
// Proofs of a missed deadline (spec v1.2 time bounds; docs/time_bounds.md).
//
// A timed formula can force, at position 0, that a propositional subformula p holds at some
// position in a window [lo, hi] of steps (F[a,b] p forces [a,b], f U[a,b] g forces g in
// [a,b], G[a,b] p forces p at a and at b, nested operators add their windows). Under the MLO
// semantics the belief mean is deterministic given the inputs, m[k+1] = A m[k] + B u[k], in
// every execution mode, and the mean of any position t of any plan (with or without a loop)
// is the mean of step s = the plan index of t <= t, reached from the initial mean by s
// admissible inputs with every mean on the way inside the state bounds. So if for every
// s <= hi no such input sequence brings the mean to a point where p's relaxation holds (each
// chance atom h'm + q sd < a relaxed to its mean constraint with the smallest sd any belief of
// a position in [lo, hi] can have, 0 or the covariance lower bound), no plan satisfies the
// formula. Each s is one LP per DNF term of p (sparse_lp.h, CLP). Proof tags:
//   "minimum-time": refuted with sd 0 (mean reachability alone);
//   "covariance-lower-bound": refuted only with the covariance lower bound of those steps.
// Only refutations that pass through a time-bounded operator are claimed (an untimed formula
// is the emptiness check's, emptiness.h).

#include <Eigen/Dense>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl {

/// Reachability of a propositional node's mean relaxation over an exact number of steps.
/// Not copyable; not thread-safe.
class MeanReachability {
 public:
  enum class Answer { kReachable, kUnreachable, kUnknown };
  /// `stop` (may be null): a raised flag ends a running LP and the call throws Interrupted.
  explicit MeanReachability(const Problem& problem, const std::atomic<bool>* stop = nullptr);
  ~MeanReachability();
  MeanReachability(const MeanReachability&) = delete;
  MeanReachability& operator=(const MeanReachability&) = delete;

  /// Whether some inputs u[0..steps-1] inside the input bounds, with means m[1..steps] inside
  /// the state bounds (both widened by twice the verifier's tolerance), bring the mean from
  /// `from` (m[0]) to a point where `node` (propositional) holds with each literal relaxed to
  /// s (a - h'm) >= q sd[atom] - margin, margin = 1e-7 (1 + |a| + q sd[atom]) (s = -1 for a
  /// negation). kUnknown: `node` is not propositional, has more than 64 DNF terms, or an LP
  /// failed.
  Answer Reachable(const Eigen::VectorXd& from, int steps, int node, const std::vector<double>& sd);
  /// The same with sd 0 for every atom.
  Answer Reachable(const Eigen::VectorXd& from, int steps, int node);

  /// LPs solved so far.
  int lp_solves() const { return lp_solves_; }

 private:
  struct Terms;
  const Problem& pb_;
  const std::atomic<bool>* stop_;
  std::unique_ptr<Terms> terms_;  // DNF per node, memoized
  int lp_solves_ = 0;
};

struct DeadlineProofOptions {
  /// Wall-clock seconds for the whole attempt; when they run out, no proof (never a wrong
  /// one). 0: no limit.
  double time_budget_seconds = 0.0;
  /// Windows that end later than this step are not tried (the LPs grow with the step).
  int max_steps = 1000;
  /// Raised from outside: the call throws Interrupted.
  const std::atomic<bool>* stop = nullptr;
};

struct DeadlineProof {
  bool proved = false;
  /// proved: "minimum-time" or "covariance-lower-bound" (plan-format.md `proof`), and the
  /// operators, their intervals and what no plan can reach in time.
  std::string proof;
  std::string proof_detail;
  /// Not proved: why (nothing forced by a deadline, a needed region reachable in time, the
  /// budget).
  std::string message;
  int lp_solves = 0;
  double seconds = 0.0;
};

/// Tries to prove that no plan satisfies the (timed) formula of `problem` because a deadline
/// forced at position 0 cannot be met. Throws Interrupted when options.stop was raised.
DeadlineProof ProveMissedDeadline(const Problem& problem, const DeadlineProofOptions& options = {});

}  // namespace idprtl
