// Internal to the feasibility search: pruning by deadlines (issue 27 item 4;
// docs/time_bounds.md, "Pruning the search"). A timed formula forces at position 0 that some
// propositional subformulas p hold at a position <= hi (F[a,b] p, f U[a,b] p, G[a,b] p at a,
// through conjunctions and nested operators). A position's mean is the mean of a plan index
// <= the position, and p can hold only where its mean relaxation (every chance literal with
// sd 0) does. So a vertex at step k whose branch had p's relaxation at no index <= hi, and from
// whose mean no input sequence brings the mean into it within hi - k steps, cannot complete to
// a plan that meets the deadline. The test "within r steps" is a necessary condition, per face
// of each DNF term of p: min over the inputs of h' m[k+r] <= a (support functions of the input
// set, the state bounds ignored): it never prunes a vertex that could still meet the deadline.

#pragma once

#include <vector>

#include <Eigen/Dense>

#include "idprtl/problem.h"

namespace idprtl {
namespace internal {
namespace fsearch {

class DeadlinePrune {
 public:
  /// The deadlines of `timed` (its formula) forced at position 0, up to 32 of them, each
  /// ending at most at `max_steps`. Copies what it needs.
  explicit DeadlinePrune(const Problem& timed, int max_steps = 1000);

  bool empty() const { return reqs_.empty(); }
  int size() const { return static_cast<int>(reqs_.size()); }
  int deadline(int i) const { return reqs_[i].hi; }

  /// Bits of the deadlines whose region's mean relaxation holds at `mean`, taken at plan
  /// index `index` (only deadlines with index <= hi count).
  unsigned Met(const Eigen::VectorXd& mean, int index) const;
  /// True iff some deadline not in `met` cannot be met any more from `mean` at index `depth`.
  bool Prunes(unsigned met, const Eigen::VectorXd& mean, int depth) const;

 private:
  struct Term {
    Eigen::MatrixXd H;  // rows s h' (s = -1 for a negation)
    Eigen::VectorXd g;  // s a, widened by a tolerance
    std::vector<Eigen::MatrixXd> HA;   // HA[r] = H A^r, r = 0..hi
    std::vector<Eigen::VectorXd> off;  // off[r] = sum_{j<r} min_u (H A^j B) u, per row
  };
  struct Req {
    int node = -1;
    int hi = 0;
    std::vector<Term> terms;
  };
  void Collect(const Problem& pb, int node, long long lo, long long hi, bool timed, int max_steps);
  bool Reachable(const Req& r, const Eigen::VectorXd& mean, int steps) const;
  std::vector<Req> reqs_;
};

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
