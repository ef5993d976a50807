#pragma once
// Unbounded emptiness of the belief abstraction (design/abstraction.md): does any run of the
// abstraction, of any length, satisfy the formula? "No" proves that no plan exists.
//
// The check builds the reachable part of an explicit product: cells of the abstraction
// (discovered from the initial mean, each transition decided exactly by Z3 over the
// rationals of the spec's doubles) times the states of a tableau automaton of the NNF formula
// (a state is the set of U/R subformulas the run still owes from the next position). It then
// looks for a reachable node whose obligations hold on the all-literals-false sink (a finite
// plan) or a reachable fair SCC (a lasso): a non-trivial SCC that, for every U subformula,
// holds a node not owing it. Neither exists => every plan is excluded.
//
// Soundness against the verifier (docs/discrete_layer.md, "Unbounded emptiness"):
// transitions are over-approximated by the verifier's tolerances (inputs and state bounds
// 1e-9 (1 + |bound|), the loop closure 1e-6 max(1, |m|)), so every plan the verifier accepts
// has its run in the product. Optionally, atoms after position 0 are tightened by a proven
// covariance lower bound (ComputeCovarianceLowerBound below, src/abstraction/covariance_bound.cc):
// by its minimum over all steps, and, where that leaves a run, in a second product that also
// counts steps up to k*, by the bound of each step (cells of step c < k* restricted to the
// means reachable from m0 in c steps).
//
// All work is counted (cells, product nodes, automaton alternatives); beyond a limit the
// answer is kTooLarge, never a verdict.

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/interrupt.h"
#include "idprtl/problem.h"

namespace idprtl {

struct EmptinessOptions {
  /// Shift every atom at positions >= 1 by q * sd_lb (CovarianceLowerBound); off: the plain
  /// mean abstraction.
  bool covariance_tightening = true;
  /// Inflate transitions by the verifier's tolerances (off only for tests of the exact
  /// abstraction).
  bool verifier_tolerances = true;
  /// When the coarse labels (state subformulas) leave a run, try again with every
  /// disjunctive state subformula split into its DNF terms (convex pieces: a negated box
  /// into its half-spaces, a union of stones into the stones) as extra label propositions.
  bool refine = true;
  /// The state subformulas (node ids, sorted) that refinement may split; empty: every
  /// disjunctive one. The others keep their coarse labels (FindRefinedWitness: the refinement
  /// driven by search failures splits only the subformulas of the cells that failed).
  std::vector<int> split_only;
  /// When the cells leave a run with every atom tightened by the bound's minimum over all
  /// steps, try a product that also counts steps (up to max_indexed_steps), each step's atoms
  /// tightened by that step's bound (steps with bounds within 0.1% of each other grouped,
  /// at most max_step_levels groups). Only its emptiness is used (a proof).
  bool index_by_step = true;
  int max_step_levels = 48;
  int max_indexed_steps = 400;
  int max_cells = 400;                // realizable cells reached (times k* with the step index)
  long long max_product_nodes = 200000;
  int max_alternatives = 4096;        // automaton successors of one node on one cell
  /// Seconds from the call; when they run out the check gives up (kTooLarge). 0: no limit.
  double time_budget_seconds = 0.0;
  /// The same in CPU seconds of the calling thread (not inflated by other processes on a
  /// loaded machine, so what it cuts does not depend on the load). 0: no limit.
  double cpu_budget_seconds = 0.0;
  /// Raised from outside to stop the check (idprtl/interrupt.h): the call then throws
  /// Interrupted, within milliseconds also in the middle of a Z3 check. Null: none.
  const std::atomic<bool>* stop = nullptr;
};

struct EmptinessResult {
  enum class Status { kEmpty, kNonEmpty, kTooLarge };
  Status status = Status::kTooLarge;
  std::string message;  // kTooLarge: the limit; otherwise a summary
  /// kEmpty: "abstraction-empty" (also empty without the covariance tightening) or
  /// "covariance-lower-bound" (empty only with it), and a readable detail.
  std::string proof;
  std::string proof_detail;
  /// kNonEmpty: a run of the product that satisfies the formula, as a lasso of cell labels
  /// (labels = required = the mean labels, constant `true` kept out of `required`);
  /// destuttered; `bound` is the BMC bound at which this lasso can be encoded.
  std::optional<AbstractPath> witness;
  int cells = 0;                 // realizable cells reached (plus the initial state)
  long long transitions = 0;     // cell transitions decided
  long long product_nodes = 0;
  double seconds = 0.0;
  /// kNonEmpty: false when a later attempt at a proof (the refined or step-indexed product)
  /// was cut by the time budget, so that a longer run may still prove emptiness.
  bool complete = true;
};

/// Decides emptiness. Throws std::runtime_error only if Z3 itself fails, Interrupted when
/// options.stop was raised.
EmptinessResult CheckEmptiness(const Problem& problem, const EmptinessOptions& options = {});

/// Refinement driven by a search failure (docs/discrete_layer.md, "Refinement"): a run of the
/// product in which every disjunctive state subformula is split into its DNF terms (convex
/// pieces) as extra label propositions, returned so that the search can follow the pieces one
/// cell at a time. Each piece that the run uses is added to `formula` (a copy of
/// problem.formula, or one that only has nodes added to it: hash-consing leaves the root's
/// meaning unchanged) as the And of its literals.
struct RefinedWitness {
  EmptinessResult::Status status = EmptinessResult::Status::kTooLarge;
  std::string message;
  /// kNonEmpty: the lasso with `required` = `labels` over nodes of `formula`: in each cell a
  /// split subformula is replaced by the pieces that hold there (And nodes); the other state
  /// subformulas are kept (constant `true` left out).
  std::optional<AbstractPath> refined;
  /// The same lasso over the coarse labels (nodes of problem.formula): what the plan file and
  /// the user see as its discrete path.
  std::optional<AbstractPath> coarse;
  int pieces = 0;  // convex pieces offered (terms of the split subformulas)
  /// kNonEmpty: each piece node of `refined` (a node of `formula`) -> the split subformulas
  /// (nodes of problem.formula) it is a DNF term of.
  std::map<int, std::vector<int>> piece_owners;
  /// kEmpty: the refined product has no accepting run, a proof as CheckEmptiness gives it
  /// ("abstraction-empty", or "covariance-lower-bound" when it is empty only with the
  /// covariance tightening), with a readable detail.
  std::string proof;
  std::string proof_detail;
};
/// Uses the same product as CheckEmptiness (tolerances, covariance tightening by the minimum
/// over steps); `options.refine` is ignored (always refined), `options.split_only` names the
/// subformulas to split (empty: all). kTooLarge past the limits, or "nothing to refine" when
/// no state subformula to split is disjunctive. Throws std::runtime_error only
/// if Z3 itself fails, Interrupted when options.stop was raised.
RefinedWitness FindRefinedWitness(const Problem& problem, Formula* formula, const EmptinessOptions& options = {});

/// The convex pieces a refined product splits a state subformula into: its DNF terms when it
/// has 2 to 64 of them (a disjunctive subformula), else none (convex, or too large to split).
/// The one test of what refinement splits (the product's labels, the synthesizer's
/// refinement driven by search failures).
std::vector<std::vector<Literal>> RefinementPieces(const Formula& formula, int node);

/// Per atom (index into Problem::atoms): a lower bound on sqrt(h' S_k h) that every plan's
/// covariance S_k satisfies at every position k >= 1, or 0 where none is proven.
/// `how` (optional) says how W was bounded.
std::vector<double> CovarianceLowerBoundSd(const Problem& problem, std::string* how = nullptr);

/// The same bound indexed by the step k (S_lb[k] = Riccati(S_lb[k-1], W_min), S_lb[0] = S0).
struct CovarianceLowerBound {
  /// at[k-1][i]: a lower bound on sqrt(h_i' S_k h_i) for every plan, k = 1..at.size().
  std::vector<std::vector<double>> at;
  /// rest[i]: a lower bound at every step k > at.size() (all zeros: nothing proven).
  std::vector<double> rest;
  /// all[i]: at every step k >= 1 (= CovarianceLowerBoundSd).
  std::vector<double> all;
  std::string how;  // how W was bounded, or why nothing is proven
  int steps = 0;    // steps of the recursions computed (the bound on later steps comes from there)
};
CovarianceLowerBound ComputeCovarianceLowerBound(const Problem& problem);

/// A proven lower bound on the diagonal of W(m) over every mean a valid plan can measure at
/// (inside state_bounds, widened by their tolerance): W itself for constant noise (its
/// diagonal); for expressions, interval evaluation (docs/discrete_layer.md). nullopt where
/// no positive bound is proven for some entry; `how` says which and why.
std::optional<Eigen::VectorXd> NoiseLowerBound(const Problem& problem, std::string* how = nullptr);

/// The shortest bound of the abstraction's satisfying runs (docs/discrete_layer.md,
/// "Shortest run"): a breadth-first search over the product of the reachable cells (the
/// plain mean abstraction that the BMC encodes, optionally inflated by the verifier's
/// tolerances, never tightened or refined) with a truth-set automaton of the formula (a state is the set of
/// U/R subformulas that hold at the current position), in which every lasso of cells has a
/// lasso of the same length. Bounds are BMC's: a finite path of n cells (positions 0..n-1)
/// has bound n - 1, a lasso of n cells (prefix and loop, the loop starting at a position
/// >= 1) has bound n. Every path DiscretePlanner can return at bound K is a run of this
/// product of bound <= K, so `at_least` > K means that BMC has no path up to bound K.
struct ShortestRunOptions {
  /// Inflate transitions by the verifier's tolerances (then `at_least` bounds the runs of
  /// every plan the verifier accepts). Off: the exact abstraction that the BMC encodes, and
  /// `at_least` is the BMC's least bound when `attained` (the synthesizer's choice: it answers
  /// for the BMC).
  bool verifier_tolerances = true;
  /// Look only for runs up to this bound (the product is built to that depth only); < 0:
  /// every run (the whole reachable product).
  int max_bound = -1;
  int max_cells = 400;
  long long max_product_nodes = 200000;
  long long max_loop_states = 2000000;  // (node, fulfilled set) states of the loop searches
  int max_branching = 4096;             // automaton successors of one node on one cell
  /// Seconds from the call (wall clock, and CPU time of the calling thread); when they run
  /// out, kTooLarge. 0: no limit.
  double time_budget_seconds = 0.0;
  double cpu_budget_seconds = 0.0;
  /// As EmptinessOptions::stop (Interrupted).
  const std::atomic<bool>* stop = nullptr;
};

struct ShortestRunResult {
  enum class Status { kDone, kTooLarge };
  Status status = Status::kTooLarge;
  /// kDone: every run of the product that satisfies the formula (so every path BMC can
  /// find) has bound >= at_least. kNoRun (a very large value) when there is none (up to
  /// max_bound, if set, then at_least = max_bound + 1 is reported instead).
  static constexpr int kNoRun = 1 << 30;
  int at_least = kNoRun;
  /// A run of bound exactly `at_least` exists in the product (false when the loop search had
  /// to ignore fairness, with more than 16 unfulfilled U subformulas in one SCC, or when
  /// nothing was found up to max_bound).
  bool attained = false;
  bool lasso = false;  // the run of bound at_least is a lasso (else a finite path)
  std::string message;
  int cells = 0;
  long long product_nodes = 0;
  double seconds = 0.0;
};

/// Throws std::runtime_error only if Z3 itself fails, Interrupted when options.stop was raised.
ShortestRunResult ShortestRunBound(const Problem& problem, const ShortestRunOptions& options = {});

}  // namespace idprtl
