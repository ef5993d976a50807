#pragma once
// Decomposition of independent robots (issue 23, item 2; docs/feasibility_search.md,
// "Decomposition"). When the dynamics A, B, the disturbance, the noise (the constant W's
// entries, and the states each state-dependent entry's expression reads), the measurement
// rows C, the input polytope's rows, the initial covariance (and under closed_loop the LQR
// weights) are block-diagonal over groups of states and inputs, and the formula is a
// conjunction (at the top level, possibly under G) of per-group subformulas plus coupling
// subformulas (atoms over several groups), each group is planned alone with the ordinary
// Synthesizer on a sub-problem of its own; the group plans are then combined in time into one
// lasso (loops unrolled to a common length, or padded by hovering where the mean can stay), and
// the combined plan is verified as a whole against the original problem. Only a verified
// combined plan is reported; anything else falls back to the joint solve.
//
// Why a group's `infeasible` is a proof for the whole: with the blocks independent, the
// belief of a joint plan projected on a group's states is exactly the belief of the group's
// sub-problem under the projected inputs (the means, and the covariances: block-diagonal initially,
// and kept so by block-diagonal A, R, C, W and, under closed_loop, the gain of block-diagonal
// weights), the input and state bounds constrain each group apart, and the group's part of the
// formula is a conjunct of the whole. So a joint plan that satisfies the formula projects to a
// group plan that satisfies the group's part; no group plan means no joint plan. This holds
// with coupling subformulas too (they are further conjuncts).

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/synthesis.h"
#include "idprtl/trajopt.h"

namespace idprtl::internal {

/// A conjunct of the formula: `node`, under G if `under_g` (the conjunct is then G node).
struct Conjunct {
  int node = -1;
  bool under_g = false;
  int group = -1;  // -1: a coupling conjunct (atoms over several groups)
};

struct Decomposition {
  /// Per group, sorted: its states, inputs and outputs (rows of C).
  std::vector<std::vector<int>> states, inputs, outputs;
  std::vector<Conjunct> conjuncts;
  /// Empty when the problem decomposes into two or more groups; otherwise why not.
  std::string why_not;
  int groups() const { return static_cast<int>(states.size()); }
  int coupling() const;
  bool decomposable() const { return why_not.empty(); }
};

/// The block structure of `problem` (deterministic: groups ordered by their first state).
Decomposition DetectDecomposition(const Problem& problem);

/// The sub-problem of group `g`: its states, inputs, outputs, noise and bounds, its initial
/// belief, the predicates its conjuncts use, and the conjunction of its conjuncts.
Problem GroupProblem(const Problem& problem, const Decomposition& d, int g);

/// Combines verified group plans (of the sub-problems `subs`) into one plan of `problem`: a
/// common prefix (the longest; shorter ones go on into their loops) and a common loop: the
/// least common multiple of the loop lengths when at most 4 times the longest (and `max_loop`),
/// else the longest, the other loops brought to a divisor of it by hovering steps where a
/// group's mean can stay, by re-steering a stretch of the loop over more steps (the same two
/// means joined exactly: a minimum-norm correction of the stretch's inputs resampled) or by
/// `retime`; each padded group plan is re-verified on its sub-problem.
/// A group plan without a loop ends in a hover. The combined plan is NOT verified here. nullopt,
/// with the reason in `why`, when no combination was found.
/// `retime(g, L)` (may be empty): group g's plan with a loop of exactly L steps, verified on
/// its sub-problem, or nullopt.
using Retimer = std::function<std::optional<Plan>(int group, int loop_length)>;
std::optional<Plan> CombinePlans(const Problem& problem, const Decomposition& d,
                                 const std::vector<Problem>& subs, const std::vector<Plan>& plans,
                                 int max_loop, const Retimer& retime, std::string* why);

/// Group plan `plan` of `sub` (found on abstract path `path`, its `cells` indexing the path's
/// cells) with its loop retimed to `loop_length` steps by the convex stage at fixed durations
/// (ConvexStage::SolveWithDurations, trajopt.h): the extra steps spread over the loop's cells,
/// or all given to its longest cell. nullopt if neither LP gives a verified plan.
std::optional<Plan> RetimeLoop(const Problem& sub, const AbstractPath& path, const Plan& plan, int loop_length,
                               double time_budget);

/// Coupling repair, where the combined plan violates coupling conjuncts under G (robots kept
/// apart): the convex stage of the whole problem (ConvexStage::SolveWithDurations, at `co`) on
/// the combined plan's own timing, over the runs of what holds at its beliefs: at each
/// position, every state subformula that holds there by the term it holds best (every child of
/// an And, the Or child of the larger robustness), and every piece of a coupling conjunct (its
/// Ands split) by that term where it holds, as the piece itself (a disjunction for the convex
/// stage's disjunct choice or MILP) where it fails. A verified plan, or nullopt with `why`.
std::optional<Plan> RepairCoupling(const Problem& problem, const Decomposition& d, const Plan& combined,
                                   const ConvexStage::Options& co, const std::atomic<bool>* stop, std::string* why);

/// What SolveByDecomposition returns: a result to report (a verified combined plan, or
/// `infeasible` proved by a group), or nullopt with the reason (`note`) to fall back.
struct DecompositionOutcome {
  std::optional<Synthesizer::Result> result;
  std::string note;
  int groups = 0;  // 0 when the problem does not decompose
};

/// Plans each group with a Synthesizer (options with decompose off, the seed, and a share of
/// `time_limit` seconds), combines and verifies. Stops at `options.stop`. `threads` (>= 1):
/// min(threads, groups) groups are solved at once, each with threads / that many threads.
/// `progress` is called from those threads, one call at a time.
/// `joint_beside`: the joint solve runs at the same time (synthesis/solve_race.cc), so the
/// coupling repair may take all the time left (alone it takes at most 30 % of the solve's
/// limit, 0.375 of `time_limit`, and leaves the rest to the joint solve that follows).
DecompositionOutcome SolveByDecomposition(const Problem& problem, const Decomposition& d,
                                          const Synthesizer::Options& options, double time_limit, int threads,
                                          const std::function<void(const Synthesizer::Iteration&)>& progress,
                                          bool joint_beside = false);

}  // namespace idprtl::internal
