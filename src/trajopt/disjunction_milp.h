#pragma once
// Disjunctions of the convex stage as a MILP (private; issue 23): a required propositional
// subformula is kept as its AND/OR tree over literals (never its DNF) and encoded with big-M
// rows and one binary per OR child and position. The convex stage (convex_stage_impl.h) adds
// these encodings to its LP lazily: only the top-level conjuncts the current point violates.

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "idprtl/formula.h"
#include "trajopt/sparse_lp.h"

namespace idprtl::internal {

/// A propositional node flattened into n-ary AND / OR nodes over literals.
struct DisjunctionTree {
  enum class Kind { kTrue, kFalse, kLiteral, kAnd, kOr };
  struct Node {
    Kind kind = Kind::kTrue;
    Literal literal;
    std::vector<int> children;
  };
  std::vector<Node> nodes;
  int root = -1;
  /// The root's conjuncts (the root itself unless it is an AND).
  std::vector<int> Conjuncts() const;
  /// Binaries one encoding of node t needs (one per OR child below it, itself included).
  int Binaries(int t) const;
};

DisjunctionTree MakeDisjunctionTree(const Formula& formula, int node);

/// Whether tree node t holds, given each literal's slack (holds iff slack >= 0).
bool TreeHolds(const DisjunctionTree& tree, int t, const std::function<double(const Literal&)>& slack);

/// One literal's LP row at one position: sum vals[i] x[cols[i]] <= rhs.
struct LiteralRow {
  std::vector<int> cols;
  std::vector<double> vals;
  double rhs = 0.0;
};

/// The encoding of one tree node at one position, kept to read the choice back.
struct EncodedNode {
  int t = -1;
  std::vector<int> binaries;      // OR: one per child
  std::vector<EncodedNode> kids;  // AND / OR: per child
};

/// Appends node t's big-M encoding to `lp` (binary columns appended, bounds [0, 1], objective 0;
/// their indices pushed to `binaries`), enforced when column z is 1 (z < 0: always). M of a
/// literal row is the largest value of its left side over the column bounds minus its rhs.
/// Returns false (lp partly extended: discard it) if a literal's M is not finite.
bool EncodeTree(const DisjunctionTree& tree, int t, int z, const std::function<LiteralRow(const Literal&)>& row_of,
                SparseLp* lp, std::vector<int>* binaries, EncodedNode* out);

/// The literals an integer point x enforces in an encoding (AND: every child; OR: the child
/// whose binary is largest).
void ChosenLiterals(const DisjunctionTree& tree, const EncodedNode& enc, const Eigen::VectorXd& x,
                    std::vector<Literal>* out);

}  // namespace idprtl::internal
