#include "idprtl/ltl.h"

#include <algorithm>
#include <stdexcept>

namespace idprtl {

namespace {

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
