#pragma once
// The continuous layer of idPRTL: belief-space Sparse-RRT feasibility search along an abstract
// path (paper section III-B, Algorithms 2 and 3; design/abstraction.md, "What the search
// receives"). See docs/feasibility_search.md.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/verify.h"

namespace idprtl {

/// Finds inputs whose MLO belief run goes through the cells of an abstract path in order and,
/// for a lasso, closes the loop; or reports how far it got.
///
/// "Goes through the cells": each position k of the run has a cell index I(k), I(0) = 0,
/// non-decreasing in steps of 0 or 1, I(H) = K for a finite path; every subformula in
/// required[I(k)] holds at belief k (on its chance atoms). With a loop to L, positions
/// l..H-1 cover cells L..K, the mean closes exactly (m[H] = m[l]) and the covariance
/// condition holds over the infinite run (checked lap by lap until the lap-start covariance
/// converges, then confirmed by VerifyPlan).
///
/// One object per Problem. Trees are kept between calls: a later Search whose required sets
/// share a prefix R_0..R_j with an earlier path continues from that tree's vertices in cells
/// 0..j (they depend on nothing else) instead of searching the prefix again.
///
/// Not copyable (it owns the trees); movable. Not thread-safe: one Search at a time.
class FeasibilitySearch {
 public:
  struct Options {
    /// N: iterations per cell; a call runs at most N (K + 1) iterations of Algorithm 2.
    int samples_per_cell = 2000;
    /// C > 0: the call also ends (kExhausted) after C N iterations in a row in which no vertex
    /// reached a deeper cell (0: never). Paths of at most C cells are not affected (their
    /// budget N (K + 1) is at most C N). The synthesizer's first Sparse-RRT slice uses it, so
    /// that a long path stuck at one cell does not spend the iterations of all its cells there
    /// before the convex stage (the tree is kept: the full search continues from it).
    int stall_cells = 0;
    /// delta_BN: BestNearest returns the cheapest active vertex within this belief distance of
    /// the sample, else the nearest one. Distances are the 2-Wasserstein bound of
    /// docs/feasibility_search.md, in state units.
    double near_radius = 0.4;
    /// delta_s: radius of a witness in Drain; a new vertex within it of a witness whose
    /// representative is cheaper is dropped. 0 keeps every vertex.
    double drain_radius = 0.2;
    /// Longest propagation T in steps; each propagation draws T uniformly from 1..this.
    int max_propagation_steps = 30;
    /// LQR weights: Q = lqr_state_weight I, R = lqr_input_weight I.
    double lqr_state_weight = 1.0;
    double lqr_input_weight = 1.0;
    /// Under closed_loop with state-dependent noise: require every atom (and input back-off)
    /// also on the noise margin's covariance, with W taken as its expectation along the true
    /// state N(m, S + D) instead of at the nominal mean (src/search/noise_margin.h,
    /// docs/closed_loop.md). The plan and VerifyPlan keep the contract's S + D. No effect
    /// under mlo or with constant noise.
    bool noise_margin = true;
    /// The margin's chance level: its atoms must hold at 1 - noise_margin_eps_factor * eps
    /// (each atom's eps; capped at 0.5). When the search with the margin finds no plan, the
    /// same call continues without it (Result::margin_fallback).
    double noise_margin_eps_factor = 2.0;
    /// False: no fallback (a search with the margin that finds no plan fails).
    bool noise_margin_fallback = true;
    /// Retire dead ends: a vertex whose propagation leaves its cell at the first step (inside
    /// the state bounds) is made inactive, so it draws no more samples (unless it is its
    /// cell's last active vertex). docs/feasibility_search.md, "Speed against OMPL's SST".
    bool retire_dead_ends = true;
    /// Chance that Propagate aims at cell k + 1 rather than cell k.
    double next_cell_probability = 0.5;
    /// Information-guided sampling, used only where the measurement noise depends on the
    /// state: this share of the target means is the most informative of
    /// `information_candidates` uniform draws in the cell's box, scored by the mutual
    /// information log det(I + W(m)^-1/2 C S C' W(m)^-1/2) of one measurement at m, with S the
    /// initial covariance plus the disturbance (invariant to the units of states and outputs).
    /// 0: uniform sampling only. docs/feasibility_search.md, "Information-guided sampling".
    double information_share = 0.0;
    int information_candidates = 8;
    /// Chance that a sampled target mean is moved to the nearest equilibrium (if that is still
    /// in the cell), so that steering can come to rest there.
    double equilibrium_target_probability = 0.5;
    /// Loop closing: most steps of a closing segment (it starts with n / m steps and adds more
    /// while the target is unreachable or the minimum-norm inputs leave the input bounds).
    int max_closing_steps = 60;
    /// One-cell loops: most steps of hovering at the equilibrium while the covariance settles.
    int max_hover_steps = 2000;
    /// Loop closing: loop-start positions tried per new vertex in cell K (L < K).
    int loop_start_candidates = 3;
    /// Laps unrolled by the loop's covariance check before giving up on convergence.
    int max_laps = 2000;
    /// Steering into small convex cells (src/search/convex_steering.h; off by default, used
    /// on the refined paths of the synthesizer's refinement): when a propagation aims at the
    /// next cell and its required set is a conjunction of literals, first one LP over the
    /// inputs of T = 1..convex_steering_steps steps (positions before T in the current cell
    /// when it is convex too, position T in the next), towards the sampled target; the LQR
    /// steering only where no T works. Only under mlo with constant noise (where the
    /// covariances do not depend on the inputs).
    bool convex_steering = false;
    int convex_steering_steps = 8;
    /// Seed of the one random engine (std::mt19937_64) of a call.
    std::uint64_t seed = 0;
    /// Wall-clock budget of one call, seconds.
    double time_budget = 30.0;
    /// Keep trees between calls and reuse the vertices of a shared required-set prefix.
    bool reuse_trees = true;
    /// A restart (against heavy-tailed run times; the synthesizer's restart schedule,
    /// docs/feasibility_search.md): the kept tree this path would continue is dropped, and the
    /// call starts from a fresh tree (which is then kept as usual).
    bool restart = false;
    /// Trees kept for reuse (least recently used dropped first).
    int max_cached_trees = 4;
    /// Time bounds (spec v1.2): the exact timed problem whose untimed over-approximation the
    /// searched problem is (it must outlive the call; same system and atoms). Its deadlines
    /// forced at position 0 prune the tree (docs/time_bounds.md, "Pruning the search"): a new
    /// vertex at step k is dropped when its branch never had a deadline's region (its mean
    /// relaxation) and no input sequence can bring the mean there by the deadline. Null: none.
    const Problem* deadlines = nullptr;

    /// True iff every field is in range; otherwise names the field and the rule in `error`.
    bool IsValid(std::string* error) const;
  };

  enum class Status {
    kFeasible,   // a verified plan
    kExhausted,  // the N (K + 1) iterations ran out
    kTimeout,    // the time budget ran out
    kStopped,    // the external stop flag was raised
  };

  struct Result {
    Status status = Status::kExhausted;
    std::string message;
    /// Present iff status is kFeasible: passes VerifyPlan, with beliefs and cells (the index
    /// function I; with a loop, cells[H] = L, since position H is the next lap's position l).
    std::optional<Plan> plan;
    /// Present iff `plan` is: VerifyPlan's verdict on exactly that plan (valid).
    std::optional<VerifyResult> verification;
    /// Largest cell index reached by any vertex (-1 if the initial belief misses R_0).
    int deepest_cell = -1;
    /// True iff cell K was reached but no loop could be closed: only the loop failed, so the
    /// exact lasso is the counterexample, not a prefix.
    bool only_loop_failed = false;
    int iterations = 0;
    long long vertices = 0;  // vertices in the tree at the end (active and inactive)
    long long active_vertices = 0;
    long long reused_vertices = 0;  // vertices taken over from an earlier call
    int reused_cells = 0;           // length of the required-set prefix shared with it
    int propagations = 0;           // Propagate calls
    int empty_propagations = 0;     // ... whose first step already left the cell
    int drained = 0;                // new beliefs dropped by Drain
    int retired_vertices = 0;       // dead ends made inactive (Options::retire_dead_ends)
    int deadline_pruned = 0;        // new vertices dropped because they can no longer meet a deadline
    int closing_attempts = 0;
    int verification_failures = 0;  // candidate plans VerifyPlan rejected (never returned)
    /// True iff the noise margin was active, found no plan, and the call went on without it
    /// (a plan then holds on the contract's S + D only).
    bool margin_fallback = false;
    double seconds = 0.0;

    bool success() const { return status == Status::kFeasible; }
    explicit operator bool() const { return success(); }
    /// One line: status, deepest cell, vertices, time.
    std::string BriefReport() const;
  };

  /// Copies the problem. Throws std::invalid_argument if (A, B) is not stabilizable.
  explicit FeasibilitySearch(const Problem& problem);
  ~FeasibilitySearch();
  FeasibilitySearch(const FeasibilitySearch&) = delete;
  FeasibilitySearch& operator=(const FeasibilitySearch&) = delete;
  FeasibilitySearch(FeasibilitySearch&&) noexcept;
  FeasibilitySearch& operator=(FeasibilitySearch&&) noexcept;

  /// Algorithm 2 on `path`. Throws std::invalid_argument for invalid options or a malformed
  /// path (empty, loop out of range, a required node that is not a propositional node of the
  /// problem's formula). Search outcomes are statuses, never exceptions. `stop`, if given, is
  /// polled every iteration.
  Result Search(const AbstractPath& path, const Options& options,
                const std::atomic<bool>* stop = nullptr);

  /// Drops every kept tree.
  void ClearCache();
  const Problem& problem() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

const char* ToString(FeasibilitySearch::Status status);

}  // namespace idprtl
