#pragma once
// The convex trajectory stage (docs/feasibility_search.md, "Convex stage"): realizes an abstract
// path by linear programs over the inputs and means, before the belief Sparse-RRT is tried.
//
// With constant measurement noise the MLO covariances S_k do not depend on the inputs, so each
// chance literal at position k is the linear constraint s h'm_k < s a - q sqrt(h' S_k h) on the
// mean (docs/atoms.md). For a fixed number of positions per cell the whole problem is then one
// LP: dynamics m_{k+1} = A m_k + B u_k, input bounds, state bounds, the required literals of the
// cell of each position with their back-offs, loop closure m[H] = m[l] as an equality, and the
// objective minimum L1 input effort sum_k |u_k|_1.
//
//   - Durations: cell by cell, the number of positions of cell j-1 before cell j is the first
//     one of an exponential growth (1, 2, 4, ... added) for which the LP of cells 0..j is
//     feasible (optionally the least, by bisection), earlier durations kept; if none up to
//     max_steps_per_cell works, the earlier durations are doubled (twice at most) and the cell
//     tried again. A loop is then closed the same way over the positions t of cell K, the cell
//     before the loop getting t - 1 more positions (position H is position l again, so the loop
//     start must lie one step from cell K), and with slower arrivals (earlier durations doubled,
//     thrice at most) if that fails. Each growth first stops after 3 disjunct-choice failures
//     in a row (slower arrivals are then tried sooner, with smaller LPs); only if every such
//     round fails and one was cut short is the whole sequence run again in full. Why not a MILP over the durations: each duration changes
//     the LP's size, so a MILP needs a time-indexed big-M model of every position against every
//     cell, far larger than the few LPs of the growth.
//   - Disjunctions (non-convex required sets, e.g. the outside of a box): each required
//     subformula is put in DNF; a single conjunction is convex and exact. Otherwise a disjunct
//     is chosen per position: the LP without the disjunctive constraints gives a reference run;
//     where it satisfies a disjunct, the one with the largest margin is kept; each stretch of
//     positions where it satisfies none gets one disjunct for the whole stretch, tried in order
//     of the smallest worst violation along the stretch, the first feasible LP kept. This is a
//     heuristic (a failure is not a proof); the LP without disjunctions is a relaxation, so its
//     infeasibility is exact for those durations.
//   - Loops: the covariance continues lap after lap; a loop position's back-off is the largest
//     over the laps until the lap-start covariance converges. The plan is then verified; if the
//     covariance does not settle, the loop is lengthened twice before the path is handed over.
//   - State-dependent noise: the covariances are computed along the earlier LPs' means (a
//     position's back-off is the largest along any of them, so the rounds settle), the LP
//     solved again at the same durations, until the plan verifies or `noise_rounds` rounds
//     fail. The first round has no means yet and uses the initial mean held still; if it finds
//     no LP, one round starts from the covariances of the proven noise floor diag(W_min)
//     (NoiseLowerBound in idprtl/emptiness.h; `noise_floor_first`), which under mlo are below
//     every plan's.
//
// Every plan returned has passed VerifyPlan.

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/verify.h"

namespace idprtl {

/// The longest plan the whole-horizon MILP (ConvexStage::SolveHorizon) is asked for by the
/// synthesizer (docs/time_bounds.md).
inline constexpr int kMaxHorizonMilpSteps = 1000;

class ConvexStage {
 public:
  enum class LpSolver { kClp, kGlpk };
  /// How a cell's disjunctive required subformulas are solved (issue 23).
  enum class Disjunctions {
    kAuto,  // a MILP where a subformula's DNF has more than max_disjuncts terms, else kDnf
    kDnf,   // LP probes over the DNF, one disjunct per stretch (more: the cell fails)
    kMilp,  // a MILP (AND/OR tree, big-M, one binary per OR child and position) for all
  };
  enum class MilpSolver { kGlpk, kCbc };

  struct Options {
    /// LP solver. CLP's dual simplex is the default: docs/feasibility_search.md measures both.
    LpSolver solver = LpSolver::kClp;
    /// Most positions of one cell tried by the duration search.
    int max_steps_per_cell = 400;
    /// Find the least duration per cell (bisection after the exponential growth); false (the
    /// default) keeps the first feasible duration of the growth 1, 2, 4, ... (less than twice
    /// the least when feasibility is monotone in the duration), with far fewer LPs (measured in
    /// docs/feasibility_search.md: 38 LPs / 0.63 s against 117 / 7.2 s on three robots).
    bool minimal_durations = false;
    /// State-dependent noise: rounds of (covariances along the means, LP) before giving up.
    int noise_rounds = 4;
    /// State-dependent noise: when the first round (covariances along the initial mean held
    /// still) finds no LP, try one round from the covariances of the proven noise floor
    /// (docs/feasibility_search.md measures it).
    bool noise_floor_first = true;
    /// Laps of the loop's covariance unrolled at most for the loop back-offs.
    int max_laps = 1000;
    /// Relative change of the lap-start covariance at which the laps stop.
    double lap_tolerance = 1e-12;
    /// A required subformula whose DNF has more disjuncts is handed over (not tried) by the
    /// LP disjunct choice; under Disjunctions::kAuto it goes to the MILP.
    int max_disjuncts = 64;
    Disjunctions disjunctions = Disjunctions::kAuto;
    /// MIP solver of the MILP path (docs/feasibility_search.md, "Disjunctions as a MILP").
    MilpSolver milp_solver = MilpSolver::kCbc;
    /// Most binaries of one MILP; a larger model is not solved (the probe falls back to the
    /// LP disjunct choice, or fails the cell where the DNF is too large, saying so).
    int max_binaries = 20000;
    /// Wall-clock limit of one MIP solve, seconds (the remaining time_budget if smaller). A MIP
    /// that hits it is a failed probe (a search failure), never an infeasibility.
    double milp_time_limit = 1.0;
    /// Margin added to every strict chance inequality: s h'm <= s a - q sigma - margin (1 + |a|).
    double margin = 1e-7;
    /// Wall-clock budget of one Solve, seconds.
    double time_budget = 10.0;
    /// Long horizons, constant noise: once more than this many positions come before the
    /// cells a duration probe changes, the probe solves only a window of the last cells from
    /// the accepted solution's state, the whole prefix where the window finds no duration
    /// (docs/feasibility_search.md, "Long horizons"). 0: always the whole prefix.
    int window_after_positions = 128;
    /// SolveHorizon only, a repair of a plan that missed a time bound (e.g. one of the untimed
    /// over-approximation): where set, every literal, or box of literals, of the unrolled
    /// formula that this plan's mean satisfies at a position before `horizon_keep_until` is
    /// kept there (its binary fixed at 1). The MILP is then a restriction to plans that keep
    /// what the reference got right up to there, a far smaller search, and its infeasibility
    /// says nothing about the shape (kFailed, never kInfeasible).
    const Plan* horizon_reference = nullptr;
    int horizon_keep_until = 0;
    /// SolveHorizon only, for a proof: every row (literals, state and input bounds) loosened
    /// by this much (relative: relaxation (1 + |rhs|)) instead of tightened by `margin`, so
    /// that an infeasible MILP also excludes plans on the rows' edges.
    double horizon_relaxation = 0.0;

    bool IsValid(std::string* error) const;
  };

  enum class Status {
    kFeasible,    // a verified plan
    kInfeasible,  // the LP without disjunctive constraints (or, on the MILP path, the MILP of
                  // the disjunctions) is infeasible for every duration tried at `failed_cell`
                  // (exact for those durations; not a proof over all)
    kFailed,      // a heuristic step failed: disjunct choice, covariance rounds, loop settling
    kTimeout,     // the time budget ran out (or the stop flag was raised)
  };

  struct Result {
    Status status = Status::kFailed;
    std::string message;
    std::optional<Plan> plan;                  // iff kFeasible
    std::optional<VerifyResult> verification;  // iff kFeasible: VerifyPlan's verdict on `plan`
    /// The cell that could not be reached (kInfeasible / kFailed), or -1.
    int failed_cell = -1;
    /// Every cell was reached; only closing the loop (or its covariance) failed.
    bool only_loop_failed = false;
    /// Positions per cell of the last LP tried (of the plan, when feasible).
    std::vector<int> durations;
    int lp_solves = 0;
    int lp_columns = 0, lp_rows = 0;  // size of the last LP solved
    int noise_rounds = 0;  // covariance rounds used (1 for constant noise)
    int milp_solves = 0;   // MIP solves (0: only LPs ran)
    double seconds = 0.0;

    bool success() const { return status == Status::kFeasible; }
  };

  /// Copies the problem.
  explicit ConvexStage(const Problem& problem);
  ~ConvexStage();
  ConvexStage(const ConvexStage&) = delete;
  ConvexStage& operator=(const ConvexStage&) = delete;

  /// Chooses the durations and solves. Throws std::invalid_argument for invalid options or a
  /// malformed path (as FeasibilitySearch::Search).
  Result Solve(const AbstractPath& path, const Options& options,
               const std::atomic<bool>* stop = nullptr);

  /// One LP (and its disjunct choice) for given positions per cell (durations[j] >= 1; with a
  /// loop, position H = sum durations is position l again). When it is infeasible, the least
  /// j whose prefix of cells 0..j is already infeasible without the disjunctive constraints
  /// is `failed_cell` (K with only_loop_failed when only the loop closure makes it so).
  Result SolveWithDurations(const AbstractPath& path, const std::vector<int>& durations,
                            const Options& options, const std::atomic<bool>* stop = nullptr);

  /// The whole-horizon MILP (docs/time_bounds.md, "Exact timing"): a plan of `steps` inputs
  /// (>= 1) with loop start `loop` (0 <= l < steps; nullopt: a plan without loop) on which the
  /// problem's own formula holds, timed or not, with no abstract path. The formula is unrolled
  /// over the plan's positions, every bounded operator over the step indices its interval
  /// names, and encoded with binaries over (literal, position) rows and big-M, as stlpy's
  /// MICP does; the MIP's choice of literals is polished by their LP, and the plan verified.
  /// State-dependent noise: rounds of (back-offs along the earlier rounds' means, MILP), as in
  /// Solve. The MIP may use the whole time budget (milp_time_limit does not apply).
  ///   kInfeasible: the MILP is infeasible at this shape, with constant noise only and no
  ///     horizon_reference (the
  ///     back-offs then do not depend on the means: exact for every plan of this shape, up to
  ///     the margin and the MIP solver's tolerances; not a proof).
  ///   kFailed: no big-M (a literal over an unbounded state), the unrolling or the binaries
  ///     too large, the MIP's time limit, or the covariance rounds did not settle.
  Result SolveHorizon(int steps, std::optional<int> loop, const Options& options,
                      const std::atomic<bool>* stop = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

const char* ToString(ConvexStage::Status status);

}  // namespace idprtl
