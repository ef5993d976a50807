#include "idprtl/ltl.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace idprtl {

namespace {

constexpr long long kNever = std::numeric_limits<long long>::max() / 4;

// The run unrolled: index t >= 0 is the t-th position of the run (0..length-1, then the
// loop l..length-1 again and again); without a loop indices from `length` on are past the
// end, where every subformula counts as false for a bounded operator (spec v1.2: its witness
// and its window must lie within the plan).
class Unrolled {
 public:
  Unrolled(const std::vector<char>& row, int length, std::optional<int> loop)
      : length_(length), loop_(loop), pre_(length + 1, 0) {
    for (int i = 0; i < length; ++i) pre_[i + 1] = pre_[i] + (row[i] ? 1 : 0);
  }
  // True positions among unrolled indices [0, t).
  long long CountBelow(long long t) const {
    if (t <= length_) return pre_[t];
    if (!loop_) return pre_[length_];
    const long long l = *loop_, p = length_ - l, extra = t - length_;
    return pre_[length_] + (extra / p) * (pre_[length_] - pre_[l]) + (pre_[l + extra % p] - pre_[l]);
  }
  // True positions among [s, e] (e may be kNever: as far as the run goes).
  long long Count(long long s, long long e) const {
    e = Cap(s, e);
    return e < s ? 0 : CountBelow(e + 1) - CountBelow(s);
  }
  // The last index that matters for a range from s to e: without a loop the last
  // position; with one, a whole lap past s covers every position reachable from s.
  long long Cap(long long s, long long e) const {
    if (!loop_) return std::min<long long>(e, length_ - 1);
    return std::min<long long>(e, s + length_);
  }

 private:
  int length_;
  std::optional<int> loop_;
  std::vector<long long> pre_;
};

// For each real position k, the smallest i >= 0 such that `row` has value `want` at the
// i-th successor of k (kNever if none). Past the end of a run without loop every row is
// false.
std::vector<long long> DistanceTo(const std::vector<char>& row, bool want, int length, std::optional<int> loop) {
  std::vector<long long> d(length + 1, kNever);
  auto step = [](long long next) { return next >= kNever ? kNever : next + 1; };
  if (!loop) {
    d[length] = want ? kNever : 0;
    for (int i = length - 1; i >= 0; --i) d[i] = (row[i] != 0) == want ? 0 : step(d[i + 1]);
  } else {
    long long carry = kNever;  // from the wrap-around; two sweeps settle the loop
    for (int sweep = 0; sweep < 2; ++sweep)
      for (int i = length - 1; i >= *loop; --i) {
        d[i] = (row[i] != 0) == want ? 0 : step(carry);
        carry = d[i];
      }
    for (int i = *loop - 1; i >= 0; --i) d[i] = (row[i] != 0) == want ? 0 : step(d[i + 1]);
  }
  return d;
}

// A timed U / R node (spec v1.2) at every real position; false at the sink.
//   f U[a,b] g at k: with D the first i where f fails, some j in [a, min(b, D)] has g.
//   f R[a,b] g at k: with D the first i where f holds, D < a, or g at every j in
//   [a, min(b, D)], all of them within the plan when it has no loop.
void EvaluateTimed(const FormulaNode& n, int length, std::optional<int> loop, const std::vector<char>& f,
                   const std::vector<char>& g, std::vector<char>* t) {
  const bool until = n.kind == NodeKind::kUntil;
  const std::vector<long long> dist = DistanceTo(f, !until, length, loop);
  const Unrolled gr(g, length, loop);
  const long long a = n.lo, b = n.hi == kInfiniteBound ? kNever : n.hi;
  for (int k = 0; k < length; ++k) {
    const long long D = dist[k];
    const long long jmax = std::min(b, D);
    bool holds;
    if (until) {
      holds = a <= jmax && gr.Count(k + a, jmax >= kNever ? kNever : k + jmax) > 0;
    } else if (D < a) {
      holds = true;
    } else {
      const long long s = k + a, e = jmax >= kNever ? kNever : k + jmax;
      if (!loop && e > length - 1) holds = false;  // needs a position past the end
      else {
        const long long ce = gr.Cap(s, e);
        holds = gr.Count(s, ce) == ce - s + 1;
      }
    }
    (*t)[k] = holds ? 1 : 0;
  }
  (*t)[length] = 0;
}

// The row of a non-leaf node from its children's rows (positions 0..length, the sink last).
void EvaluateInner(const Formula& formula, int id, int length, std::optional<int> loop,
                   std::vector<std::vector<char>>* truth) {
  const FormulaNode& n = formula.node(id);
  const int P = length + 1;
  std::vector<char>& t = (*truth)[id];
  t.assign(P, 0);
  switch (n.kind) {
    case NodeKind::kTrue: t.assign(P, 1); break;
    case NodeKind::kFalse: break;
    case NodeKind::kLiteral: break;  // only reached as a leaf
    case NodeKind::kAnd:
      for (int i = 0; i < P; ++i) t[i] = (*truth)[n.left][i] && (*truth)[n.right][i];
      break;
    case NodeKind::kOr:
      for (int i = 0; i < P; ++i) t[i] = (*truth)[n.left][i] || (*truth)[n.right][i];
      break;
    case NodeKind::kUntil:
    case NodeKind::kRelease: {
      if (n.timed()) {
        EvaluateTimed(n, length, loop, (*truth)[n.left], (*truth)[n.right], &t);
        break;
      }
      const bool until = n.kind == NodeKind::kUntil;
      const std::vector<char>& f = (*truth)[n.left];
      const std::vector<char>& g = (*truth)[n.right];
      // f U g = g | (f & X(f U g));  f R g = g & (f | X(f R g)).
      auto update = [&](int i, char next) {
        return static_cast<char>(until ? (g[i] || (f[i] && next)) : (g[i] && (f[i] || next)));
      };
      // Sink: a self loop, its fixpoint from the start value.
      t[length] = update(length, until ? 0 : 1);
      t[length] = update(length, t[length]);
      if (!loop) {
        for (int i = length - 1; i >= 0; --i) t[i] = update(i, t[i + 1]);
      } else {
        char carry = until ? 0 : 1;  // start value at the wrap-around
        for (int sweep = 0; sweep < 2; ++sweep) {
          for (int i = length - 1; i >= *loop; --i) {
            t[i] = update(i, carry);
            carry = t[i];
          }
          carry = t[*loop];
        }
        for (int i = *loop - 1; i >= 0; --i) t[i] = update(i, t[i + 1]);
      }
      break;
    }
  }
}

}  // namespace

// Positions 0..length-1 are real; position `length` is a virtual sink (every literal false,
// repeating forever) that gives a finite sequence the "every continuation" semantics. With
// a loop the sink is never reached. Fixpoints are computed over the successor graph by
// backward sweeps: U starts from false (least), R from true (greatest); two sweeps settle
// a lasso, since a value computed along the loop can change at most once per sweep.
LassoEvaluation::LassoEvaluation(const Formula& formula, int length,
                                 std::optional<int> loop_start, LeafLevel level,
                                 const std::function<bool(int, int)>& leaf)
    : length_(length), loop_(loop_start), root_(formula.root()) {
  if (length <= 0) throw std::invalid_argument("LassoEvaluation: empty sequence");
  if (loop_ && (*loop_ < 0 || *loop_ >= length))
    throw std::invalid_argument("LassoEvaluation: loop start out of range");
  const int P = length + 1;
  truth_.assign(formula.size(), {});
  std::vector<char> is_leaf(formula.size(), 0);
  if (level == LeafLevel::kStateSubformulas)
    for (int s : formula.StateSubformulas()) is_leaf[s] = 1;

  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    std::vector<char>& t = truth_[id];
    const bool constant = n.kind == NodeKind::kTrue || n.kind == NodeKind::kFalse;
    if (!constant &&
        (is_leaf[id] || (level == LeafLevel::kLiterals && n.kind == NodeKind::kLiteral))) {
      t.assign(P, 0);
      for (int i = 0; i < length; ++i) t[i] = leaf(id, i) ? 1 : 0;
      t[length] = formula.IsPropositional(id) && formula.HoldsWithAllLiteralsFalse(id);
      continue;
    }
    EvaluateInner(formula, id, length_, loop_, &truth_);
  }
}

int LassoEvaluation::Next(int position) const {
  if (position == length_ - 1 && loop_) return *loop_;
  return position >= length_ ? length_ : position + 1;
}

LeafRemovalEvaluation::LeafRemovalEvaluation(const Formula& formula, int length, std::optional<int> loop_start,
                                             const std::function<bool(int, int)>& leaf)
    : formula_(formula),
      length_(length),
      loop_(loop_start),
      truth_(LassoEvaluation(formula, length, loop_start, LeafLevel::kStateSubformulas, leaf).truth()) {
  is_leaf_.assign(formula.size(), 0);
  for (int s : formula.StateSubformulas()) {
    const NodeKind kind = formula.node(s).kind;
    if (kind != NodeKind::kTrue && kind != NodeKind::kFalse) is_leaf_[s] = 1;
  }
  parents_.assign(formula.size(), {});
  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    if (is_leaf_[id]) continue;  // (a leaf's own children are not evaluated)
    if (n.left >= 0) parents_[n.left].push_back(id);
    if (n.right >= 0 && n.right != n.left) parents_[n.right].push_back(id);
  }
}

bool LeafRemovalEvaluation::Holds() const {
  const int root = formula_.root();
  return root >= 0 && !truth_[root].empty() && truth_[root][0];
}

const std::vector<int>& LeafRemovalEvaluation::Ancestors(int leaf) {
  auto it = ancestors_.find(leaf);
  if (it != ancestors_.end()) return it->second;
  std::vector<char> seen(formula_.size(), 0);
  std::vector<int> stack{leaf}, out;
  while (!stack.empty()) {
    const int x = stack.back();
    stack.pop_back();
    for (int p : parents_[x])
      if (!seen[p]) {
        seen[p] = 1;
        out.push_back(p);
        stack.push_back(p);
      }
  }
  std::sort(out.begin(), out.end());  // children before parents
  return ancestors_.emplace(leaf, std::move(out)).first->second;
}

bool LeafRemovalEvaluation::TryRemove(int node, int position) {
  if (position < 0 || position >= length_) throw std::invalid_argument("LeafRemovalEvaluation: position out of range");
  if (node < 0 || node >= formula_.size() || !is_leaf_[node] || truth_[node].empty() || !truth_[node][position])
    return Holds();  // nothing changes
  const std::vector<int>& up = Ancestors(node);
  saved_.resize(up.size());
  for (size_t i = 0; i < up.size(); ++i) saved_[i] = truth_[up[i]];
  truth_[node][position] = 0;
  for (int id : up) EvaluateInner(formula_, id, length_, loop_, &truth_);
  if (Holds()) return true;
  truth_[node][position] = 1;
  for (size_t i = 0; i < up.size(); ++i) truth_[up[i]].swap(saved_[i]);
  return false;
}

bool HoldsOnLasso(const Formula& formula, int length, std::optional<int> loop_start,
                  LeafLevel level, const std::function<bool(int, int)>& leaf) {
  return LassoEvaluation(formula, length, loop_start, level, leaf).Holds();
}

}  // namespace idprtl
