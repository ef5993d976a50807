#include "idprtl/ltl.h"

#include <stdexcept>

namespace idprtl {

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
    t.assign(P, 0);
    const bool constant = n.kind == NodeKind::kTrue || n.kind == NodeKind::kFalse;
    if (!constant &&
        (is_leaf[id] || (level == LeafLevel::kLiterals && n.kind == NodeKind::kLiteral))) {
      for (int i = 0; i < length; ++i) t[i] = leaf(id, i) ? 1 : 0;
      t[length] = formula.IsPropositional(id) && formula.HoldsWithAllLiteralsFalse(id);
      continue;
    }
    switch (n.kind) {
      case NodeKind::kTrue: t.assign(P, 1); break;
      case NodeKind::kFalse: break;
      case NodeKind::kLiteral: break;  // only reached as a leaf
      case NodeKind::kAnd:
        for (int i = 0; i < P; ++i) t[i] = truth_[n.left][i] && truth_[n.right][i];
        break;
      case NodeKind::kOr:
        for (int i = 0; i < P; ++i) t[i] = truth_[n.left][i] || truth_[n.right][i];
        break;
      case NodeKind::kUntil:
      case NodeKind::kRelease: {
        const bool until = n.kind == NodeKind::kUntil;
        const std::vector<char>& f = truth_[n.left];
        const std::vector<char>& g = truth_[n.right];
        // f U g = g | (f & X(f U g));  f R g = g & (f | X(f R g)).
        auto update = [&](int i, char next) {
          return static_cast<char>(until ? (g[i] || (f[i] && next)) : (g[i] && (f[i] || next)));
        };
        // Sink: a self loop, its fixpoint from the start value.
        t[length] = update(length, until ? 0 : 1);
        t[length] = update(length, t[length]);
        if (!loop_) {
          for (int i = length - 1; i >= 0; --i) t[i] = update(i, t[i + 1]);
        } else {
          char carry = until ? 0 : 1;  // start value at the wrap-around
          for (int sweep = 0; sweep < 2; ++sweep) {
            for (int i = length - 1; i >= *loop_; --i) {
              t[i] = update(i, carry);
              carry = t[i];
            }
            carry = t[*loop_];
          }
          for (int i = *loop_ - 1; i >= 0; --i) t[i] = update(i, t[i + 1]);
        }
        break;
      }
    }
  }
}

int LassoEvaluation::Next(int position) const {
  if (position == length_ - 1 && loop_) return *loop_;
  return position >= length_ ? length_ : position + 1;
}

bool HoldsOnLasso(const Formula& formula, int length, std::optional<int> loop_start,
                  LeafLevel level, const std::function<bool(int, int)>& leaf) {
  return LassoEvaluation(formula, length, loop_start, level, leaf).Holds();
}

}  // namespace idprtl
