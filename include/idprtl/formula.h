#pragma once
// PRTL formulas in negation normal form (NNF), stored as a hash-consed DAG.
//
// Grammar and semantics: ../shared/contracts/spec-format.md. After parsing, `!` appears only
// on atoms (probabilistic negation), `F f` is `true U f`, `G f` is `false R f`, `f -> g` is
// `!f | g`. Nodes are stored children first, so a pass in index order is bottom-up.
//
// Time bounds (spec v1.2): a U or R node carries an interval [lo, hi] of steps; the
// unbounded operators of v1.1 are [0, kInfiniteBound], so a v1.1 formula has exactly the
// nodes it had before. F[a,b] f is `true U[a,b] f`, G[a,b] f is `false R[a,b] f`.

#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace idprtl {

enum class NodeKind { kTrue, kFalse, kLiteral, kAnd, kOr, kUntil, kRelease };

/// The upper bound of an unbounded interval ([a, inf]).
inline constexpr int kInfiniteBound = std::numeric_limits<int>::max();
/// The largest finite bound a formula may name (spec v1.2).
inline constexpr int kMaxTimeBound = 1000000;

/// An atom (index into Problem::atoms) or its probabilistic negation.
struct Literal {
  int atom = -1;
  bool negated = false;
  bool operator==(const Literal&) const = default;
  auto operator<=>(const Literal&) const = default;
};

struct FormulaNode {
  NodeKind kind = NodeKind::kTrue;
  int left = -1;   // first operand (kAnd, kOr, kUntil, kRelease)
  int right = -1;  // second operand
  Literal literal;  // kLiteral only
  int lo = 0;                 // kUntil / kRelease: the interval [lo, hi] of steps
  int hi = kInfiniteBound;    // kInfiniteBound: unbounded above
  /// True iff a U / R node has an interval other than [0, inf] (not stutter-invariant).
  bool timed() const { return lo != 0 || hi != kInfiniteBound; }
};

/// An NNF formula: nodes in topological order (children before parents) and a root.
/// Identical subformulas share one node. Copyable and movable.
class Formula {
 public:
  Formula();

  // Construction (hash-consed; the boolean constants are simplified away where trivial).
  int True();
  int False();
  int Lit(Literal literal);
  int And(int a, int b);
  int Or(int a, int b);
  int Until(int a, int b, int lo = 0, int hi = kInfiniteBound);
  int Release(int a, int b, int lo = 0, int hi = kInfiniteBound);
  void set_root(int root) { root_ = root; }

  int root() const { return root_; }
  const std::vector<FormulaNode>& nodes() const { return nodes_; }
  const FormulaNode& node(int i) const { return nodes_[i]; }
  int size() const { return static_cast<int>(nodes_.size()); }

  /// True iff the subformula at `node` has no U or R.
  bool IsPropositional(int node) const { return propositional_[node]; }

  /// True iff a node reachable from the root has a time bound (FormulaNode::timed).
  bool IsTimed() const;

  /// The same formula with each time window of an always shared with the timed operators
  /// beside it (docs/discrete_layer.md, "Shared windows"): in a conjunction that has a
  /// conjunct `G[0,b] f` (b may be infinite), every other conjunct `l U[a',b'] r` or
  /// `l R[a',b'] r` with a finite b' <= b becomes `(l & f) U[a',b'] (r & f)` (resp. R): its
  /// positions 0..b' lie in the always's window, where f holds. An equivalence on every run,
  /// applied bottom-up; returns the node of the result (nodes are added, none changed). It
  /// changes nothing where no timed operator lies inside such a window.
  int ShareWindows(int node);

  /// The untimed formula that this one implies (docs/discrete_layer.md, "Time bounds"):
  /// the formula with shared windows (ShareWindows, an equivalence), then
  /// every timed node reachable from the root is replaced, bottom-up, by
  ///   f U[a,b] g -> f U g,  F[a,b] f -> F f (the same rule, f = true),
  ///   f R[a,b] g -> F (f | g)  (G[a,b] g -> F g, since f = false),
  /// so any run that satisfies this formula at a position satisfies the result there. The
  /// result keeps every node of this formula at its index (new nodes are appended and the
  /// root moved), so node indices held elsewhere (predicates) stay valid; without time bounds
  /// it is an identical copy.
  Formula Untimed() const;
  /// Untimed()'s nodes added to this formula (the root stays): returns the untimed root.
  /// ParseFormula does this for a timed formula, so that the node of every subformula of
  /// the untimed formula (a discrete cell of it) exists in the parsed one too.
  int AddUntimedNodes();

  /// The state subformulas (paper Def. 3, design/abstraction.md): the maximal propositional
  /// subformulas reachable from the root, in increasing node order.
  std::vector<int> StateSubformulas() const;

  /// Nodes reachable from the root, in increasing (bottom-up) order.
  std::vector<int> Reachable() const { return Reachable(root_); }
  /// Nodes reachable from `node` (itself included), in increasing order; empty if node < 0.
  std::vector<int> Reachable(int node) const;

  /// Literals occurring under `node`, sorted and unique.
  std::vector<Literal> LiteralsUnder(int node) const;

  /// Disjunctive normal form of a propositional node: its terms (conjunctions of literals,
  /// each sorted and unique), without duplicate terms. `true` is one empty term, `false` none.
  /// A term may hold a literal and its negation (see IsContradictory).
  /// Returns false if `node` is not propositional (U / R) or the DNF would have more than
  /// `max_terms` terms.
  bool Dnf(int node, int max_terms, std::vector<std::vector<Literal>>* terms) const;

  /// True iff a sorted term holds an atom and its negation. No belief satisfies both exactly
  /// (P(h'x <= a) > 1 - eps and P(h'x > a) > 1 - eps); within the verifier's tolerances a
  /// deterministic belief on the boundary can, so only searches may drop such terms, never
  /// a proof.
  static bool IsContradictory(const std::vector<Literal>& term);

  /// Truth of a node when every literal is false (an uncertain belief) at every position: the
  /// all-literals-false sink of ltl.h. For a propositional node its value under that
  /// valuation; on the constant sequence `f U g` and `f R g` both hold iff `g` does. A timed
  /// node is false there: the sink stands for the positions after a plan without loop,
  /// where a bounded operator finds neither its witness nor its window (spec v1.2).
  bool HoldsWithAllLiteralsFalse(int node) const;

  /// Truth of a propositional node under a literal valuation.
  bool EvaluatePropositional(int node, const std::function<bool(const Literal&)>& literal) const;

  /// Text of the subformula at `node`, with `F`/`G` for `true U`/`false R` and a time bound
  /// as `F[a,b]`, `U[a,inf]` (none for [0, inf], as in v1.1); atom names
  /// from `atom_names` (a negated atom prints as `!name`).
  /// `aliases` (optional) names whole subformulas, e.g. a box predicate's conjunction.
  std::string ToString(int node, const std::vector<std::string>& atom_names,
                       const std::map<int, std::string>* aliases = nullptr) const;
  std::string ToString(const std::vector<std::string>& atom_names) const {
    return ToString(root_, atom_names);
  }

 private:
  int Add(const FormulaNode& n);
  std::vector<FormulaNode> nodes_;
  std::vector<char> propositional_;
  std::map<std::tuple<int, int, int, int, int, int, int>, int> index_;
  int root_ = -1;
};

/// Error from the formula parser: `column` is 1-based in the formula text.
struct FormulaParseError {
  int column = 0;
  std::string message;  // e.g. "unknown predicate 'pole3'"
};

/// Parses `text` by the contract's grammar into NNF. `predicate_node(name, negated, formula)`
/// returns the node of a predicate or its negation (or -1 if there is no such predicate).
/// Nesting deeper than `kMaxFormulaDepth` is rejected. Returns false and fills `error` on bad
/// input; never throws for bad text.
inline constexpr int kMaxFormulaDepth = 500;
bool ParseFormula(const std::string& text,
                  const std::function<int(const std::string& name, bool negated, Formula& f)>&
                      predicate_node,
                  Formula* formula, FormulaParseError* error);

}  // namespace idprtl
