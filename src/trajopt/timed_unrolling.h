#pragma once
// A formula unrolled over the positions of one plan shape (private; issue 27 item 4): an AND/OR
// DAG whose leaves are (literal, position) pairs, with the meaning of idprtl/ltl.h's
// LassoEvaluation over literals: positions 0..length-1 of a lasso with loop start l, or of a
// finite sequence followed by the all-literals-false sink; a bounded operator evaluated on the
// positions its interval names (windows wrap into the loop; without a loop a window or witness
// past the end is false). Untimed U / R on a loop are the least / greatest fixpoint, unrolled
// as the evaluator's two backward sweeps; a bounded operator's window is cut where its
// positions start to repeat (later terms are implied by earlier ones), so a node costs
// O(length) DAG nodes per position whatever its bounds.
//
// The DAG is what the horizon MILP (ConvexStage::SolveHorizon) encodes with binaries, as
// stlpy's MICP encodes an STL formula over its horizon (Kurtz and Lin 2022): one binary per
// conjunction of leaves (a box at a position) and per leaf used elsewhere, a continuous
// [0, 1] variable per other AND / OR node, z <= z_child (AND), z <= sum z_child (OR),
// z_root = 1. A node with z > 0 then holds, by induction down to the binaries, whose rows are
// enforced at z = 1.

#include <algorithm>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "idprtl/formula.h"
#include "trajopt/disjunction_milp.h"
#include "trajopt/sparse_lp.h"

namespace idprtl::internal {

struct PositionDag {
  enum class Kind { kTrue, kFalse, kLeaf, kAnd, kOr };
  struct Node {
    Kind kind = Kind::kTrue;
    Literal literal;    // kLeaf
    int position = -1;  // kLeaf
    std::vector<int> children;
  };
  std::vector<Node> nodes;  // children before parents; 0 is true, 1 is false
  int root = -1;

  /// Truth of the root under a valuation of the leaves.
  bool Holds(const std::function<bool(const Literal&, int position)>& leaf) const;
  int Leaves() const;
  /// An AND of leaves only (a box at a position): one binary in the encoding.
  bool IsBox(int i) const {
    return nodes[i].kind == Kind::kAnd && std::all_of(nodes[i].children.begin(), nodes[i].children.end(),
                                                      [&](int c) { return nodes[c].kind == Kind::kLeaf; });
  }
};

/// The formula's root unrolled over `length` positions (>= 1) with an optional loop start.
/// Returns nullopt when the DAG would exceed `max_nodes` nodes.
std::optional<PositionDag> UnrollOverPositions(const Formula& formula, int length, std::optional<int> loop,
                                               int max_nodes = 2000000);

/// The last position a bounded formula (every U / R reachable from the root timed with a
/// finite upper bound) can look at from position 0, or nullopt if some operator is unbounded:
/// a plan without loop of that many steps decides it (its positions 0..horizon).
std::optional<long long> FormulaHorizon(const Formula& formula);

/// A lower bound on the positions that a plan without loop needs to satisfy the formula at
/// position 0 (past its end nothing holds): a literal needs its position, F[a,b] g at least
/// a + g's, G[a,b] g (b finite) b + g's, and so on (and / or: max / min). A value past any
/// horizon (kNeverHolds) where no finite plan can satisfy it (false, an unbounded always).
inline constexpr long long kNeverHolds = 1LL << 50;
long long FormulaMinPositions(const Formula& formula);

/// The DAG's encoding in `lp` (columns appended, objective 0): one binary per conjunction of
/// leaves (its rows all enforced at 1) and per leaf referred to elsewhere, pushed to
/// `binaries`; one continuous [0, 1] column per other AND / OR node. `row_of(literal,
/// position)` gives a leaf's row. Returns false if a leaf's big-M is not finite (an unbounded
/// column). `columns` receives, per DAG node, its column (-1: none).
/// `tighten` > 0: each enforced row gets tighten * (1 + M) less room (at z = 1 it is
/// sum vals x <= rhs - tighten (1 + M)), so that a MIP point within the solver's integrality
/// tolerance still satisfies the exact rows.
bool EncodePositionDag(const PositionDag& dag, const std::function<LiteralRow(const Literal&, int)>& row_of,
                       SparseLp* lp, std::vector<int>* binaries, std::vector<int>* columns, double tighten = 0.0);

/// The (literal, position) rows an integer point `x` of the encoding enforces.
std::vector<std::pair<Literal, int>> EnforcedLeaves(const PositionDag& dag, const std::vector<int>& columns,
                                                     const Eigen::VectorXd& x);

}  // namespace idprtl::internal
