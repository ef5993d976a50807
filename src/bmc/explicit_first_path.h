#pragma once
// The discrete layer's first proposal without Z3 (private to the library; docs/discrete_layer.md,
// "Explicit first path").
//
// For small abstractions an explicit-state search answers the first Next() faster than setting
// up Z3 (a context costs about 1.7 ms to create and delete, a first check about 1.8 ms, while
// the whole solve of a small reach-avoid task can take less). It builds only the part of the
// abstraction of design/abstraction.md that it visits:
//   - cells are realizable labels, each found by a small branch-and-bound over the disjunctive
//     normal forms of the state subformulas with GLPK linear programs (strict atoms by a
//     positive margin), or by evaluating the label of a sampled point;
//   - transitions c -> c' the same way, over a witness (z, u) with A z + B u in R(c');
//   - the formula by progression over the cells (an obligation is a positive Boolean
//     combination of the U and R subformulas, kept as a minimal monotone DNF), which prunes
//     every prefix that no continuation can satisfy and decides finite paths; a lasso is
//     accepted by the LTL evaluator (ltl.h) on its cells.
// Breadth first over (cell, obligation) states, lassos closed by bounded cycle search, in
// order of the BMC bound, so the first path found has the smallest bound of every path the
// search can see.
//
// It never proves that no path exists: floating-point LPs can miss a transition on a boundary,
// and every limit below ends the search. Then, and after the first Block(), DiscretePlanner
// uses Z3 as before. Everything is counted, nothing timed, so the answer is deterministic.

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl::internal {

struct ExplicitPathLimits {
  // The label search (FindExplicitFirstPath up to max_subformulas):
  int max_subformulas = 12;   // non-constant state subformulas (2^12 labels enumerated)
  int max_temporal = 60;      // U and R subformulas (bits of an obligation)
  int max_terms = 64;         // DNF terms of one disjunction in a subformula or its negation
  int max_bound = 16;         // largest bound searched (also at most DiscretePlanner's)
  int max_lps = 400;          // linear programs solved
  int max_states = 4000;      // (cell, obligation) states kept
  int max_cycle_nodes = 2000;  // loop cells tried while closing loops
  int max_evaluations = 2000;   // lassos checked with the LTL evaluator
  // The chain search (above max_subformulas; FindExplicitChainPath): no bound of its own
  // (the caller's max_bound), work limited instead.
  int chain_max_terms = 8;        // terms of an obligation (it stays linear in the path)
  int chain_max_cells = 2000;     // realizable cells found
  int chain_max_states = 100000;  // (cell, obligation) states kept
  int chain_max_lps = 20000;      // linear programs solved, at most
  // ... and at most max(chain_min_lps, chain_lps_per_square n^2) for n non-constant state
  // subformulas: the chains it is built for take about 0.6-1 n^2 (visit r boxes in order,
  // with or without obstacles, r = 16..128: 244-15,406 LPs), while a formula it cannot follow
  // (a 5-robot patrol, n = 15) used all 20,000 (5.7 s) before it gave up.
  int chain_min_lps = 400;
  int chain_lps_per_square = 2;
  int chain_max_cycle_nodes = 20000;  // loop cells tried; beyond, longer loops are not tried
  // Programs of the cells' branch and bound (CellGeometry::SolveProgram) per LP allowed: most
  // are settled by interval arithmetic or the box's centre without an LP, and were not counted,
  // so a branch and bound over many disjunctions (28 separated pairs of 8 robots, 4 terms each)
  // ran for minutes within its LP limit. The chains take 19-24 per LP (visit 128 boxes,
  // shuffled or with obstacles: 235k and 300k programs).
  int programs_per_lp = 64;
  // Raised from outside (the solve's time limit or Ctrl-C): the search ends without a path.
  const std::atomic<bool>* stop = nullptr;
};

struct ExplicitPath {
  std::vector<std::vector<int>> labels;  // full labels: sorted node ids, `true` nodes included
  std::optional<int> loop;               // loop start (>= 1), or none for a finite path
  /// Per cell, a mean with exactly that label (re-checked in doubles: inside the state
  /// bounds, every atom decided with margin); cell 0's is the initial mean.
  std::vector<Eigen::VectorXd> witnesses;
};

struct ExplicitPathSearch {
  std::optional<ExplicitPath> path;
  std::string outcome;  // "path", or why none was returned (a limit, or none up to a bound)
  int lps = 0, states = 0, cycle_nodes = 0, evaluations = 0;
  long long programs = 0;     // programs of the cells' branch and bound (most without an LP)
  int rechecked_points = 0;  // LP solutions re-checked before use
  int rejected_points = 0;   // of these, outside the program by our (exact) reading
};

/// The non-constant nodes of `subformulas`, in order (bit j of a label is the j-th).
std::vector<int> NonConstantNodes(const Formula& formula, const std::vector<int>& subformulas);

/// `initial_bits[s]`: whether subformulas[s] holds at the initial belief (its label).
/// Above limits.max_subformulas this is FindExplicitChainPath.
ExplicitPathSearch FindExplicitFirstPath(const Problem& problem, const std::vector<int>& subformulas,
                                         const std::vector<char>& initial_bits, int max_bound,
                                         const ExplicitPathLimits& limits);

/// The search for many state subformulas (explicit_chain_search.cc, docs/discrete_layer.md
/// "Explicit first path"): cells are found as the successors of the cells reached (every
/// label one step can reach, by a search over the bits), obligations are simplified with
/// implications between U/R subformulas (F(b1 & F b2) implies F b2), and given up on when
/// one has more than chain_max_terms terms; loops come from a table of the cell graph's
/// cycles, shortest first. Breadth first in order of the bound, as FindExplicitFirstPath.
ExplicitPathSearch FindExplicitChainPath(const Problem& problem, const std::vector<int>& subformulas,
                                         const std::vector<char>& initial_bits, int max_bound,
                                         const ExplicitPathLimits& limits);

}  // namespace idprtl::internal
