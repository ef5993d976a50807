#pragma once
// LTL evaluation of an NNF formula over a finite or lasso-shaped sequence of positions.
//
// A lasso of `length` positions with loop start l repeats positions l..length-1 forever.
// Without a loop the sequence is finite and a formula holds iff it holds for every
// continuation (the contract's finite semantics). Because NNF formulas are monotone in
// their literals and an uncertain belief makes every literal false, that is the same as
// appending one position where every literal is false, repeating forever: U must be
// fulfilled inside the sequence, and R / G hold only where released inside it.
//
// U is a least fixpoint, R a greatest one. Cost O(nodes x positions).
//
// Time bounds (spec v1.2): a timed U / R node is evaluated exactly on the positions (k + j is
// the j-th successor of k, so windows wrap into the loop); without a loop its witness and
// its window must lie within the sequence (positions past the end satisfy nothing), and it
// is false at the sink. Also O(positions) a node, whatever the bounds (prefix sums over the
// prefix and the loop).
//
// The evaluator works at two levels: over literals (the plan verifier asks the truth of
// each literal at each position) or over state subformulas (the discrete layer asks the
// truth of each maximal propositional subformula at each position). It shares no code with
// the Z3 encoding that it is used to check.

#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "idprtl/formula.h"

namespace idprtl {

enum class LeafLevel {
  kLiterals,          // leaves are kLiteral nodes (and the constants)
  kStateSubformulas,  // leaves are Formula::StateSubformulas() nodes
};

/// Truth of every node reachable from the root at every position:
/// `truth[node][position]`, positions 0..length-1 (unreached nodes are left empty).
/// `leaf(node, position)` gives the truth of a leaf at a real position; the constants
/// `true` and `false` are evaluated here and never asked.
class LassoEvaluation {
 public:
  LassoEvaluation(const Formula& formula, int length, std::optional<int> loop_start,
                  LeafLevel level, const std::function<bool(int node, int position)>& leaf);

  bool Holds() const { return length_ > 0 && truth_[root_][0]; }
  bool Holds(int node, int position) const { return truth_[node][position]; }
  /// Every row: truth()[node][position], positions 0..length (the last one the sink).
  const std::vector<std::vector<char>>& truth() const { return truth_; }
  int length() const { return length_; }
  std::optional<int> loop_start() const { return loop_; }

  /// Successor of a position (length for the virtual sink of a finite sequence).
  int Next(int position) const;

 private:
  int length_;
  std::optional<int> loop_;
  int root_;
  std::vector<std::vector<char>> truth_;  // [node][position], size length_ + 1 (sink)
};

/// A LassoEvaluation over state subformulas whose leaves can be switched off one at a time
/// (MinimizeRequired): TryRemove(node, k) makes leaf `node` false at position k and
/// recomputes only the nodes above it; if the formula still holds at position 0 the change
/// stays, else it is undone. Every answer equals a fresh LassoEvaluation of the changed leaves.
class LeafRemovalEvaluation {
 public:
  LeafRemovalEvaluation(const Formula& formula, int length, std::optional<int> loop_start,
                        const std::function<bool(int node, int position)>& leaf);
  bool Holds() const;
  /// True (and kept) iff the formula holds with leaf `node` false at `position` as well. A
  /// node that is not a leaf, or a leaf already false there, changes nothing.
  bool TryRemove(int node, int position);

 private:
  const std::vector<int>& Ancestors(int leaf);
  const Formula& formula_;
  int length_;
  std::optional<int> loop_;
  std::vector<std::vector<char>> truth_;
  std::vector<char> is_leaf_;
  std::vector<std::vector<int>> parents_;
  std::map<int, std::vector<int>> ancestors_;
  std::vector<std::vector<char>> saved_;
};

/// Convenience: does the formula hold at position 0?
bool HoldsOnLasso(const Formula& formula, int length, std::optional<int> loop_start,
                  LeafLevel level, const std::function<bool(int node, int position)>& leaf);

}  // namespace idprtl
