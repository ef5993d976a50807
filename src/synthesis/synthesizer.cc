// Algorithm 4 (idPRTL): BMC proposes, the feasibility search disposes, failures go back as
// counterexamples (a prefix up to the cell that was not reached, or the exact lasso when only
// the loop failed), bounds deepen inside the discrete layer up to max_bound.
//
// Verdicts (plan-format 1.1): `infeasible` only with a proof that holds for every plan of
// every length (Result::proof names it); "no abstract path up to bound K" is `unknown`, and so
// is running out of paths after a counterexample (a search failure is not a proof).

#include "idprtl/synthesis.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>
#include <sstream>
#include <stdexcept>

#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/interrupt.h"
#include "idprtl/search.h"
#include "idprtl/steering.h"
#include "idprtl/trajopt.h"
#include "idprtl/verify.h"
#include "bmc/explicit_first_path.h"
#include "synthesis/deadline_stop.h"
#include "synthesis/horizon_retimer.h"
#include "synthesis/horizon_shapes.h"
#include "trajopt/timed_unrolling.h"
#include "synthesis/refinement.h"
#include "synthesis/proof_thread.h"
#include "synthesis/retry_schedule.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;

// With a user's max_bound, how long BMC's first call may run before the shortest-run search
// is asked whether any path exists up to that bound (docs/discrete_layer.md, "Shortest run").
constexpr double kShortcutSliceSeconds = 0.05;
// The portfolio's first Sparse-RRT slice ends after this many cells' samples in a row without a
// deeper cell (FeasibilitySearch::Options::stall_cells): on a long path it would otherwise spend
// the samples of every cell at the one it is stuck at (r = 128 boxes in order, 258 cells, seed 0:
// 2.9 s before the convex stage, which then solves it in a second; with 32, 0.7 s). Paths of at
// most 32 cells are not affected. 16 also cut slices that succeed later (the shuffled family of
// benchmarks/long_sequence.py, whose legs cross the map), 32 did not there.
constexpr int kSliceStallCells = 32;

// With one thread, the unbounded check's wall-clock budget: this share of the time limit, at
// least 1 s (check_emptiness below; a convex stage leaves two such shares while the check has
// not run).
constexpr double kCheckShare = 0.1;

// With the automatic bound, the deepest bound the explicit chain search's first proposal may
// have (its work limits end it long before on large problems).
constexpr int kExplicitProbeBound = 100000;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string PathText(const Problem& pb, const AbstractPath& path) {
  std::string s;
  for (int k = 0; k < path.size(); ++k) {
    if (k) s += " -> ";
    if (path.loop && *path.loop == k) s += "loop[ ";
    std::string cell;
    for (const std::string& name : CellNames(pb, path.required[k])) cell += (cell.empty() ? "" : ", ") + name;
    s += "{" + cell + "}";
  }
  if (path.loop) s += " ]";
  return s;
}

// Consecutive cells with the same required set ask the search for the same thing twice (the
// index function may stay in a cell as long as it likes), so they are merged before the
// search; `first[j]` is the first original cell of merged cell j. The loop start keeps its
// own merged cell, so that the loop still begins where the discrete path says.
AbstractPath MergeRepeatedCells(const AbstractPath& path, std::vector<int>* first) {
  AbstractPath out;
  out.bound = path.bound;
  first->clear();
  for (int k = 0; k < path.size(); ++k) {
    const bool loop_here = path.loop && *path.loop == k;
    if (k > 0 && !loop_here && path.required[k] == out.required.back()) continue;
    if (loop_here) out.loop = static_cast<int>(out.required.size());
    out.required.push_back(path.required[k]);
    out.labels.push_back(path.labels[k]);
    first->push_back(k);
  }
  return out;
}

// What every stage returns with a plan: the plan and VerifyPlan's verdict on it.
struct StagePlan {
  const std::optional<Plan>& plan;
  const std::optional<VerifyResult>& verification;
};

}  // namespace

Synthesizer::Result Synthesizer::SolveInto(Result* result_out) {
  const Clock::time_point start = Clock::now();
  Result& result = *result_out;
  Statistics& st = result.statistics;
  // The anytime schedule (synthesis/retry_schedule.h): Sparse-RRT failures per merged path,
  // its rounds, its restarts, and the soft blocks to retry when BMC runs out of paths.
  internal::RetrySchedule schedule({std::max(1, options_.search_attempts), options_.restart_unit});
  // Time bounds: the layers solve the untimed over-approximation (problem_); a plan counts
  // only if it satisfies the exact timed formula (given_). A plan that misses a time bound is
  // a search failure (the path is searched again, then soft-blocked), never a proof.
  const bool timed = untimed_ != nullptr;
  int missed_time_bounds = 0;
  std::optional<VerifyResult> timed_verdict;
  std::string last_miss;
  auto meets_time_bounds = [&](const std::optional<Plan>& plan) {
    if (!timed) return true;
    if (!plan) return false;
    timed_verdict = VerifyPlan(given_, *plan);
    if (timed_verdict->valid) return true;
    ++missed_time_bounds;
    last_miss = timed_verdict->message;
    // Kept in the result until a verdict replaces it: Solve() adds it to a stop's message.
    result.message = "; " + std::to_string(missed_time_bounds) + " plan" + (missed_time_bounds == 1 ? "" : "s") +
                     " of the untimed over-approximation missed the time bounds (and the horizon MILP found no plan "
                     "of their shapes), the last: " + last_miss;
    return false;
  };
  bool exact_timed_proof = false;  // an infeasible verdict proved on the timed formula itself
  auto finish = [&](Status status, std::string message) {
    if (timed && status == Status::kInfeasible && !exact_timed_proof) {
      message += " (the untimed formula that the timed one implies: so none satisfies the timed one either)";
      result.proof_detail += " (on the untimed over-approximation of the time-bounded formula, docs/discrete_layer.md)";
    }
    if (timed && status == Status::kUnknown && missed_time_bounds > 0) message += result.message;
    st.restarts = schedule.restarts();
    st.retried_paths = schedule.retried();
    result.status = status;
    result.message = std::move(message);
    // Plan format 1.1: a closed-loop plan carries F and D (control.h), whichever stage found it.
    if (problem_.execution.closed_loop() && result.plan && result.plan->estimates.empty())
      AttachEstimates(problem_, &*result.plan);
    st.total_seconds = Since(start);
    st.other_seconds = std::max(0.0, st.total_seconds - st.StageSeconds());
    return result;
  };
  auto remaining = [&] { return options_.time_limit - Since(start); };
  auto stopped = [&] { return options_.stop && options_.stop->load(); };

  // max_bound 0: automatic. BMC starts with kDefaultBound; if it runs out before any
  // counterexample, the emptiness check (emptiness.h) decides: no run of the abstraction at
  // all is a proof, and otherwise its witness says how deep BMC must look.
  const bool automatic_bound = options_.max_bound == 0;
  DiscretePlanner::Options bmc_options;
  bmc_options.max_bound = automatic_bound ? kDefaultBound : options_.max_bound;
  bmc_options.initial_bound = std::min(2, bmc_options.max_bound);
  bmc_options.time_budget_seconds = options_.time_limit;
  bmc_options.stop = options_.stop;
  auto planner = std::make_unique<DiscretePlanner>(problem_, bmc_options);
  FeasibilitySearch search(problem_);
  std::optional<EmptinessResult> emptiness;
  // The unbounded check (emptiness.h), run at most once on this thread, or on a thread of its
  // own beside the search (threads >= 2, synthesis/proof_thread.h).
  // With one thread, as before: when BMC runs out, or when the first proposal fails in the
  // search (then the solve is not a quick one anyway), with a share of the time limit as its
  // wall-clock budget (10 %, at least 1 s: on large products, e.g. 8 robots with 24
  // subformulas, the enumeration of cells can take minutes; giving up only loses the proof).
  // `kUpFront`: the run before any proposal, for its witness; it gets at most 1 s of the share
  // (on 8 robots the enumeration does not finish in 3 s, which then only delayed the solve),
  // and if it gave up, the run when BMC runs out gets the whole share again.
  // With threads: the up-front run is the same (its witness decides the first proposal, so it
  // must not race); the thread starts before the first proposal (after the up-front run, if
  // that did not settle it), with the whole time left, and the solve goes on beside it; its
  // answer is taken where the single-threaded solve would run the check. Where the solve needs the answer to go on (kNeeded: BMC ran out before any
  // counterexample) it waits for it; elsewhere (kIfReady) it only takes a finished answer.
  // Returns true if the check proved the problem infeasible (result.proof set).
  enum class Need { kUpFront, kNeeded, kIfReady };
  const bool proof_thread_allowed = threads_ >= 2;
  // One thread: the check's wall-clock budget (a convex stage leaves two of them before it).
  const double check_share = std::max(1.0, kCheckShare * options_.time_limit);
  bool emptiness_short = false;
  auto take_emptiness = [&](EmptinessResult r) {
    emptiness = std::move(r);
    if (emptiness->status != EmptinessResult::Status::kEmpty) return false;
    result.proof = emptiness->proof;
    result.proof_detail = emptiness->proof_detail;
    return true;
  };
  auto start_proof_thread = [&](std::chrono::milliseconds delay = std::chrono::milliseconds(0)) {
    if (proof_thread_) return;
    EmptinessOptions eo;
    eo.time_budget_seconds = std::max(0.05, remaining());
    proof_thread_ = std::make_unique<internal::ProofThread>(problem_, eo, &proof_raised_, delay);
  };
  auto check_emptiness = [&](Need need = Need::kIfReady) -> bool {
    // A short (up-front) run settles nothing that more time could change: not its give-up,
    // nor a run of the product whose proof attempts (refined, step-indexed) it cut.
    const bool settled = emptiness && !(emptiness_short && need != Need::kUpFront &&
                                        (emptiness->status == EmptinessResult::Status::kTooLarge ||
                                         !emptiness->complete));
    if (settled) return false;
    if (need != Need::kUpFront && proof_thread_allowed) {
      start_proof_thread();
      if (need == Need::kIfReady && !proof_thread_->done()) return false;
      const Clock::time_point t0 = Clock::now();
      std::optional<EmptinessResult> r = proof_thread_->Wait(options_.stop);
      st.emptiness_seconds += Since(t0);
      if (!r) throw Interrupted();  // the stop flag (Solve reports a proof if there is one)
      emptiness_short = false;
      return take_emptiness(std::move(*r));
    }
    const Clock::time_point t0 = Clock::now();
    EmptinessOptions eo;
    eo.time_budget_seconds =
        std::max(0.05, std::min(remaining(), need == Need::kUpFront ? std::min(1.0, check_share) : check_share));
    eo.stop = options_.stop;
    emptiness_short = need == Need::kUpFront && (check_share > 1.0 || proof_thread_allowed);
    EmptinessResult r = CheckEmptiness(problem_, eo);
    st.emptiness_seconds += Since(t0);
    const bool proved = take_emptiness(std::move(r));
    if (!proved && proof_thread_allowed &&
        (emptiness->status == EmptinessResult::Status::kTooLarge || !emptiness->complete))
      start_proof_thread();
    return proved;
  };
  auto infeasible_by_proof = [&] {
    return finish(Status::kInfeasible, result.proof == "covariance-lower-bound"
                                           ? "no belief of any plan can satisfy the formula (covariance lower bound)"
                                           : "the abstraction has no run that satisfies the formula, of any length");
  };
  // A raised stop flag ends the solve: with the proof thread's proof if it has one (its flag
  // raised the stop flag), else `unknown` with the reason (interrupted, the time limit).
  auto on_stop = [&] {
    if (proof_thread_ && proof_thread_->proved()) {
      take_emptiness(*proof_thread_->Wait(nullptr));
      return infeasible_by_proof();
    }
    return finish(Status::kUnknown, stop_reason_());
  };
  ConvexStage convex(problem_);
  // Time bounds: the whole-horizon MILP of the exact timed formula (synthesis/horizon_retimer.h;
  // docs/time_bounds.md, "Exact timing"), where a plan of the untimed over-approximation missed
  // the time bounds, and in turns of its own. The untimed layers go first, so a loose deadline
  // costs nothing (their first plan meets it). A failure there is no counterexample: the path
  // goes on as a search failure. Its proof (a bounded formula, constant noise) ends the solve.
  internal::HorizonRetimer horizon(given_, options_, timed, start, &st, &progress_);
  const double retime_budget = horizon.retime_budget();
  auto retime = [&](const std::optional<Plan>& plan) { return horizon.Retime(plan); };
  auto accept_horizon = [&](int searches_so_far) {
    st.iterations = searches_so_far;
    if (horizon.proved()) {
      exact_timed_proof = true;
      result.proof = "horizon-milp";
      result.proof_detail = horizon.proof_detail();
      return finish(Status::kInfeasible, "no plan satisfies the bounded formula: the whole-horizon MILP is infeasible at "
                                         "every plan length that could satisfy it (constant noise: exact)");
    }
    st.stage = "horizon_milp";
    result.plan = *horizon.found().plan;
    result.path.reset();  // no abstract path
    timed_verdict = horizon.found().verification;
    return finish(Status::kFeasible, "plan found by the horizon MILP and verified: " + horizon.found().verification->message);
  };
  // The convex stage is deterministic in the (merged) abstract path: a path it failed on is
  // not solved again when a later iteration proposes it again (the same cells with another
  // bound or other repeated cells), its result is reused (timeouts are not kept).
  std::map<std::string, ConvexStage::Result> convex_failures;
  auto convex_key = [](const AbstractPath& p) {
    std::string key = p.loop ? std::to_string(*p.loop) : "-";
    for (const auto& cell : p.required) {
      key += '|';
      for (int node : cell) key += std::to_string(node) + ',';
    }
    return key;
  };
  // Time bounds: one path's convex stage may not take the whole limit on its first try while
  // the horizon MILP, the exact method for a timed formula, waits for an iteration to end (on
  // a 40-step door puzzle the first path's MILP of its disjunctions took all 30 s, and the
  // horizon MILP's turn never came). Its budget on a path is the horizon MILP's share of the
  // limit, doubled at every timeout on that path, so every path still gets unbounded time as
  // the limit grows (docs/time_bounds.md, "Turns, the other way").
  std::map<std::string, double> convex_timed_budget;
  bool convex_timed_out = false;  // in the last iteration (the horizon MILP's next turn)
  const bool constant_noise = !problem_.system.noise.state_dependent();
  // Refinement driven by search failures (synthesis/refinement.h): the pieces of the
  // non-convex subformulas required up to the failed cell, in the product, then the
  // continuous layer on the refined run; each split set at most once.
  internal::FailureRefinement refinement(problem_);
  // The Sparse-RRT's options that come from ours: every search (the slice, the full search,
  // the refined path's) starts from these.
  // `failures`: the searches of this merged path that failed so far. The margin's plans are
  // the ones whose chances hold when flown (docs/closed_loop.md), so the fallback to the
  // search without it waits until the margin had `margin_only_attempts` searches of the path
  // (or half the time limit is used): a fallback in the first search that fails gave the
  // closed-loop quadrotor plans without the margin on seeds where a later search with it
  // succeeds.
  auto search_options = [&](int failures) {
    FeasibilitySearch::Options o;
    o.samples_per_cell = options_.samples;
    o.noise_margin = options_.noise_margin;
    o.noise_margin_eps_factor = options_.noise_margin_eps_factor;
    o.information_share = options_.information_share;
    o.deadlines = timed && options_.deadline_pruning ? &given_ : nullptr;  // prune by the exact timed problem's deadlines
    o.noise_margin_fallback =
        options_.noise_margin_fallback &&
        (failures >= options_.margin_only_attempts || Since(start) > 0.5 * options_.time_limit);
    return o;
  };

  // With 7 or more non-constant state subformulas the explicit first-path search often gives
  // up (it declines above 12) and Z3's first path can take seconds (visit 10 boxes in any
  // order: > 60 s), while the emptiness check takes milliseconds to a few tenths: run it first,
  // and hand its witness (minimized required sets) to the search as the first proposal if it
  // fits the bound. Smaller problems keep the explicit search (a whole solve can take 2 ms).
  std::optional<AbstractPath> first_proposal;
  {
    int non_constant = 0;
    for (int node : problem_.formula.StateSubformulas()) {
      const NodeKind kind = problem_.formula.node(node).kind;
      if (kind != NodeKind::kTrue && kind != NodeKind::kFalse) ++non_constant;
    }
    // Above 12 the explicit search is the chain search (docs/discrete_layer.md): it finds a
    // visit of 64 boxes in order in a fraction of a second, while the emptiness check's
    // product needs seconds there (and gives up within its share at 128 boxes), and Z3 at the
    // deep bound its witness asks for does not answer in minutes. Its path goes first, at its
    // own bound (automatic bound: however deep; else up to max_bound); the emptiness check
    // runs first only where it gives up.
    if (non_constant > internal::ExplicitPathLimits().max_subformulas) {
      DiscretePlanner::Options xo = bmc_options;
      if (automatic_bound) xo.max_bound = kExplicitProbeBound;
      xo.initial_bound = std::min(xo.initial_bound, xo.max_bound);
      const Clock::time_point t0 = Clock::now();
      DiscretePlanner::Result x = ExplicitFirstPath(problem_, xo);
      st.bmc_seconds += Since(t0);
      if (x.has_path()) {
        if (automatic_bound && x.bound > bmc_options.max_bound) {
          bmc_options.initial_bound = x.bound;
          bmc_options.max_bound = x.bound + kDefaultBound / 2;
          planner = std::make_unique<DiscretePlanner>(problem_, bmc_options);
        }
        first_proposal = std::move(x.path);
      }
    }
    if (non_constant >= 7 && !first_proposal && !skip_upfront_emptiness_) {
      if (check_emptiness(Need::kUpFront)) return infeasible_by_proof();
      if (emptiness->status == EmptinessResult::Status::kNonEmpty) {
        AbstractPath w = *emptiness->witness;
        if (automatic_bound && w.bound > bmc_options.max_bound) {
          bmc_options.initial_bound = w.bound;
          bmc_options.max_bound = w.bound + kDefaultBound / 2;
          planner = std::make_unique<DiscretePlanner>(problem_, bmc_options);
        }
        if (w.bound <= bmc_options.max_bound) {
          w.required = MinimizeRequired(problem_.formula, w.required, w.loop);
          first_proposal = std::move(w);
        }
      }
    }
  }

  // With threads, the proof runs beside everything that follows from here on (the convex
  // stage and the search can take the whole time limit on their first path: the belief
  // stepping stones' first convex stage did), unless the up-front run settled it. It starts
  // after kProofDelay, so that a quick solve (the quadrotor: 7 ms) pays for no check.
  constexpr std::chrono::milliseconds kProofDelay(200);
  if (proof_thread_allowed &&
      (!emptiness || emptiness->status == EmptinessResult::Status::kTooLarge || !emptiness->complete))
    start_proof_thread(kProofDelay);

  // The merged search problems (required sets and loop) whose loop the search failed to
  // close. An exact-lasso block excludes one lasso of labels; another lasso with other labels
  // but the same merged required sets would give the search the same problem again, so it is
  // blocked at once (issue 13 item 5). Prefix blocks are on merged required sets already.
  std::set<std::pair<std::vector<std::vector<int>>, std::optional<int>>> failed_lassos;
  std::set<std::string> hard_lassos;  // keys of those blocked by exact counterexamples
  int searches = 0;
  bool shortcut_pending = !automatic_bound;
  std::string shortest_note;  // set when the shortest-run search answered for BMC
  // With the automatic bound, the bound is raised when every soft block has had this many
  // retry rounds (and again one round later), so that every bound gets its share too.
  int bound_level = 0;
  // Releases the least-tried soft block (all its handles) for its next round; false without
  // soft blocks.
  auto release_least_tried = [&] {
    std::optional<internal::RetrySchedule::Release> r = schedule.ReleaseLeastTried();
    if (!r) return false;
    for (int handle : r->handles) planner->Release(handle);
    return true;
  };
  constexpr double kBmcSliceSeconds = 1.0;
  std::map<std::string, int> loop_only_failures;  // of them, the last ones in a row that only missed the loop
  constexpr int kLoopOnlyFailuresBeforeRefining = 3;
  if (options_.horizon_milp_only) {
    std::vector<internal::PlanShape> shapes = internal::FirstHorizonShapes(given_.formula, kMaxHorizonMilpSteps);
    if (internal::FormulaHorizon(given_.formula) && !shapes.empty()) shapes = {shapes.back()};  // the whole horizon
    for (const internal::PlanShape& shape : shapes) {
      if (stopped()) return on_stop();
      if (horizon.TryShape(shape, remaining())) return accept_horizon(0);
    }
    if (stopped()) return on_stop();
    return finish(Status::kUnknown, shapes.empty() ? "horizon MILP: no plan shape of at most " + std::to_string(kMaxHorizonMilpSteps) + " steps"
                                                   : horizon.last() + " (the horizon MILP alone, --stage horizon_milp: no proof)");
  }
  if (stopped()) return on_stop();
  for (int iteration = 0;; ++iteration) {
    if (stopped()) return on_stop();
    if (remaining() <= 0) return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) + " s reached");
    if (options_.max_iterations > 0 && searches >= options_.max_iterations)
      return finish(Status::kUnknown, "iteration limit of " + std::to_string(options_.max_iterations) + " reached");
    // After a convex stage that ran out of time, the turn goes through the open shapes: the
    // untimed layers are stuck on an expensive path, and the shapes before the deciding one
    // are often infeasible at once (the held-out 40-step door puzzle: 16 and 32 steps in
    // milliseconds, 40 steps in 9 s, after a 12 s convex stage). Otherwise one shape, so that
    // the untimed layers' next plan, whose repair is often quick, comes soon (key_door_det:
    // 2.7 s; through the shapes its 50-step MILP took 12 s).
    if (iteration > 0 && horizon.Turn(convex_timed_out)) return accept_horizon(searches);
    convex_timed_out = false;

    Clock::time_point t = Clock::now();
    DiscretePlanner::Result proposal;
    if (first_proposal) {
      proposal.status = DiscretePlanner::Status::kPath;
      proposal.bound = first_proposal->bound;
      proposal.path = std::move(first_proposal);
      first_proposal.reset();
    } else if (shortcut_pending && st.blocked == 0) {  // (a fresh planner would lose blocks)
      // A user's max_bound: BMC gets a short slice first. If it has not answered by then, the
      // shortest-run search (ShortestRunBound, on the same exact abstraction that BMC
      // encodes) may show that no path exists up to max_bound: that is BMC's "exhausted",
      // without unrolling every bound. Otherwise a fresh planner (the same answers as
      // without the slice: Z3's state after a timeout would depend on the timing) goes on.
      shortcut_pending = false;
      planner->set_time_budget(std::min(remaining(), kShortcutSliceSeconds));
      proposal = planner->Next();
      if (proposal.status == DiscretePlanner::Status::kUnknown && remaining() > 0 && !stopped()) {
        const Clock::time_point t1 = Clock::now();
        ShortestRunOptions so;
        so.max_bound = bmc_options.max_bound;
        // The exact abstraction, as the BMC encodes it: this answers for the BMC (a bounded
        // `unknown`, no proof). Inflated by the verifier's tolerances it can have shorter runs
        // that the BMC does not (a step of exactly |u| onto a strict face), and answer nothing.
        so.verifier_tolerances = false;
        so.stop = options_.stop;
        so.cpu_budget_seconds = std::max(1.0, 0.02 * options_.time_limit);
        so.time_budget_seconds = std::max(0.05, std::min(remaining(), 4 * so.cpu_budget_seconds));
        const ShortestRunResult shortest = ShortestRunBound(problem_, so);
        st.emptiness_seconds += Since(t1);
        if (shortest.status == ShortestRunResult::Status::kDone && shortest.at_least > bmc_options.max_bound) {
          proposal = DiscretePlanner::Result{};
          proposal.status = DiscretePlanner::Status::kExhausted;
          proposal.bound = bmc_options.max_bound;
          proposal.message = shortest.message;
          shortest_note = shortest.message;
        } else {
          planner = std::make_unique<DiscretePlanner>(problem_, bmc_options);
          planner->set_time_budget(remaining());
          proposal = planner->Next();
        }
      }
    } else {
      // With soft blocks in force a slow BMC call must not hold up their retries: it gets a
      // slice (a tenth of the time left, at least kBmcSliceSeconds), and when the slice runs
      // out the least-tried soft block is released (below). (The closed-loop quadrotor under
      // nominal noise, seed 2: a Z3 check at bound 30 with a lasso block ran 58 s of 60.)
      const bool slice = schedule.has_soft_blocks();
      planner->set_time_budget(slice ? std::min(remaining(), std::max(kBmcSliceSeconds, 0.1 * remaining())) : remaining());
      proposal = planner->Next();
    }
    st.bmc_seconds += Since(t);
    st.bound = proposal.bound;
    if (proposal.status == DiscretePlanner::Status::kUnknown) {
      if (stopped()) return on_stop();
      if (remaining() > 0 && release_least_tried()) continue;
      return finish(Status::kUnknown, remaining() <= 0 ? "time limit reached in the discrete layer (" + proposal.message + ")"
                                                       : "discrete layer: " + proposal.message);
    }
    if (proposal.status == DiscretePlanner::Status::kExhausted) {
      if (st.blocked == 0) {
        // Only a bound-free argument is a proof (plan-format 1.1); "none up to K" is unknown.
        if (check_emptiness(Need::kNeeded)) return infeasible_by_proof();
        if (automatic_bound && emptiness->status == EmptinessResult::Status::kNonEmpty &&
            emptiness->witness->bound > bmc_options.max_bound) {
          // The abstraction has a path, deeper than BMC looked: look as deep as it needs,
          // from the witness's bound (a path exists there; stuttering keeps it at every larger
          // bound).
          bmc_options.initial_bound = emptiness->witness->bound;
          bmc_options.max_bound = emptiness->witness->bound + kDefaultBound / 2;
          planner = std::make_unique<DiscretePlanner>(problem_, bmc_options);
          continue;
        }
        // The BMC encoding is exact where the emptiness check allows the verifier's tolerances:
        // its "no path at any bound" is a proof only when the emptiness check did not find a run.
        if (proposal.no_path_at_any_bound && emptiness->status != EmptinessResult::Status::kNonEmpty) {
          result.proof = "abstraction-empty";
          result.proof_detail = "the bound-independent constraints of the BMC encoding are unsatisfiable, so the "
                                "abstraction has no path that satisfies the formula at any bound";
          return finish(Status::kInfeasible, "the abstraction has no path that satisfies the formula, at any bound");
        }
        std::string why = "no abstract path up to bound " + std::to_string(proposal.bound) +
                          " (a bounded result, not a proof)";
        if (!shortest_note.empty()) why += "; " + shortest_note;
        if (emptiness->status == EmptinessResult::Status::kNonEmpty && emptiness->witness->bound > proposal.bound)
          why += "; the abstraction has a path at bound " + std::to_string(emptiness->witness->bound) +
                 ", raise --max-bound";
        else if (emptiness->status == EmptinessResult::Status::kNonEmpty)
          // The emptiness check's run uses the verifier's tolerances; BMC's exact encoding has
          // no path at that bound, nor up to this one: the run exists only within tolerance.
          why += "; the abstraction has a run at bound " + std::to_string(emptiness->witness->bound) +
                 " only within the verifier's tolerances (BMC's exact encoding has no path up to bound " +
                 std::to_string(proposal.bound) +
                 "): the spec may be feasible only within the verifier's tolerance, and a larger --max-bound "
                 "helps only if an exact path is longer than that";
        else
          why += "; " + emptiness->message;
        return finish(Status::kUnknown, why);
      }
      if (check_emptiness()) return infeasible_by_proof();
      // Anytime (docs/anytime_search.md): search failures are no proof. With the automatic
      // bound, a deeper bound first once every soft block has had more than `bound_level`
      // rounds; else the least-tried soft block goes back to the search for a round twice as
      // long.
      const bool deeper_may_help = automatic_bound && !proposal.no_path_at_any_bound && !proposal.soft_blocks_at_any_bound;
      if (deeper_may_help && (!schedule.has_soft_blocks() || schedule.least_round() > bound_level)) {
        ++bound_level;
        bmc_options.max_bound = planner->max_bound() + kDefaultBound / 2;
        planner->RaiseMaxBound(bmc_options.max_bound);
        continue;
      }
      if (release_least_tried()) continue;
      // Only exact counterexamples (the convex stage's infeasible LPs) exclude the paths left:
      // more time does not change that, but the proof may still come (it is waited for).
      if (check_emptiness(Need::kNeeded)) return infeasible_by_proof();
      const std::string n = std::to_string(st.blocked) + (st.blocked == 1 ? " counterexample" : " counterexamples");
      if (proposal.no_path_at_any_bound)
        return finish(Status::kUnknown, "every abstract path, at every bound, is excluded by exact counterexamples of the "
                                        "convex stage (" + n + "; infeasible LPs for the durations tried, not a proof)");
      return finish(Status::kUnknown, "max bound " + std::to_string(proposal.bound) +
                                          " reached: every abstract path up to it is excluded by exact counterexamples of the "
                                          "convex stage (" + n + "); raise --max-bound");
    }
    const AbstractPath& proposed = *proposal.path;
    std::vector<int> first_cell;
    const AbstractPath path = MergeRepeatedCells(proposed, &first_cell);
    // The merged path's key: of the convex stage's failures and of the search's schedule.
    const std::string key = convex_key(path);

    // A merged lasso that failed before, proposed again with other labels: blocked at once,
    // hard if the convex stage's exact counterexample blocked it, soft if searches did (unless
    // it is in a retry round now).
    if (failed_lassos.count({path.required, path.loop}) && (hard_lassos.count(key) || schedule.soft_blocked(key))) {
      if (hard_lassos.count(key)) planner->Block(Counterexample::ExactLasso(proposed));
      else schedule.AddSoftBlock(key, planner->BlockSoft(Counterexample::ExactLasso(proposed)));
      ++st.blocked;
      continue;
    }
    const internal::RetrySchedule::Search planned = schedule.Next(key);
    bool restart_pending = planned.restart;  // the first search of this iteration restarts
    Iteration it;
    it.index = ++searches;  // (a restart of BMC with a deeper bound is no iteration)
    // A plan from any stage comes with VerifyPlan's verdict on exactly that plan (it is not
    // changed after it): that verdict is the one given, rather than a second verification of
    // the same plan (about 0.1 ms of a 0.5 ms reach-avoid solve).
    auto accept = [&](const StagePlan& found, const char* stage, std::string outcome,
                      const std::string& summary, const AbstractPath* shown = nullptr) {
      if (!found.plan || !found.verification || !found.verification->valid)
        throw std::logic_error(std::string("internal error: stage ") + stage +
                               " returned a plan without a valid verdict of the verifier");
      st.iterations = searches;
      st.stage = stage;
      it.success = true;
      it.outcome = std::move(outcome);
      it.elapsed = Since(start);
      if (progress_) progress_(it);
      result.plan = *found.plan;
      result.path = shown ? *shown : path;
      return finish(Status::kFeasible, summary + (timed ? timed_verdict->message : found.verification->message));
    };
    it.bound = proposal.bound;
    it.path = PathText(problem_, path);
    it.cells = path.size();

    // Portfolio: a short Sparse-RRT slice, the convex stage, then the Sparse-RRT in full.
    std::string convex_note;
    if (options_.convex_stage && options_.rrt_first_samples > 0) {
      FeasibilitySearch::Options slice = search_options(schedule.failures(key));
      slice.restart = restart_pending;
      restart_pending = false;
      slice.samples_per_cell = problem_.system.n() <= options_.rrt_first_max_states
                                   ? options_.samples
                                   : std::min(options_.rrt_first_samples, options_.samples);
      slice.seed = (options_.seed + static_cast<std::uint64_t>(iteration)) ^ 0x9e3779b97f4a7c15ULL;
      slice.time_budget = std::max(1e-3, remaining());
      slice.stall_cells = kSliceStallCells;
      t = Clock::now();
      FeasibilitySearch::Result quick = search.Search(path, slice, options_.stop);
      st.search_seconds += Since(t);
      st.tree_nodes += quick.vertices;
      if (quick.success() && meets_time_bounds(quick.plan)) {
        it.deepest_cell = quick.deepest_cell;
        it.vertices = quick.vertices;
        return accept({quick.plan, quick.verification}, "sparse_rrt",
                      "feasible (Sparse-RRT slice of " + std::to_string(slice.samples_per_cell) + " samples per cell" +
                          (quick.margin_fallback ? "; without the noise margin" : "") + ")",
                      "plan found and verified: ");
      }
      if (quick.success() && retime(quick.plan)) return accept_horizon(searches);
      if (quick.status == FeasibilitySearch::Status::kStopped) return on_stop();
      if (remaining() <= 0) return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) + " s reached");
    }
    if (options_.convex_stage) {
      ConvexStage::Options co;
      co.time_budget = std::max(1e-3, remaining());
      // One thread, and the check has not run: a convex stage may take the whole limit on its
      // first path (the belief stepping stones' did, and their proof, 0.8 s, never ran). Until
      // the check has had its turn, a convex stage leaves two of the check's shares of the
      // limit; when it runs out there, the check runs (one share), then the path goes on to the
      // search as after any convex timeout. Once the check has run, the stage's budget is the
      // time left again. (A quarter of the limit was tried first; in one A/B run the stlpy
      // narrow passage's convex stage was then cut at 5 s and its plan came at 19.6 s, not 9.7.)
      // (The stage checks its budget between LPs; one LP can run long, so the share is also a
      // stop flag of its own, which ends an LP inside the simplex: a kTimeout.)
      const bool check_pending = !proof_thread_allowed && !emptiness;
      const auto cached = convex_failures.find(key);
      const bool reused = cached != convex_failures.end();
      std::optional<internal::DeadlineStop> share_stop;
      const double whole = co.time_budget;
      double* timed_budget = nullptr;
      if (timed && !reused) {
        timed_budget = &convex_timed_budget.try_emplace(key, retime_budget).first->second;
        co.time_budget = std::min(co.time_budget, *timed_budget);
      }
      if (check_pending && !reused)
        co.time_budget = std::min(co.time_budget, std::max(1.0, remaining() - 2 * check_share));
      if (co.time_budget < whole)
        share_stop.emplace(options_.stop, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                             std::chrono::duration<double>(co.time_budget)));
      co.disjunctions = options_.disjunctions;
      co.milp_solver = options_.milp_solver;
      t = Clock::now();
      ConvexStage::Result lp = reused ? cached->second : convex.Solve(path, co, share_stop ? share_stop->flag() : options_.stop);
      share_stop.reset();
      st.convex_seconds += Since(t);
      if (!reused) {
        ++st.convex_plans;
        st.convex_lp_solves += lp.lp_solves;
        st.convex_milp_solves += lp.milp_solves;
        if (lp.milp_solves > 0) st.convex_program = "milp";
        else if (st.convex_program.empty()) st.convex_program = "lp";
        if (!lp.success() && lp.status != ConvexStage::Status::kTimeout && !stopped())
          convex_failures.emplace(key, lp);
        if (timed_budget && lp.status == ConvexStage::Status::kTimeout) {
          *timed_budget *= 2;
          convex_timed_out = true;
        }
      }
      const bool lp_missed = lp.success() && !meets_time_bounds(lp.plan);
      if (lp_missed && !stopped() && remaining() > 0) {
        // The least durations per cell (bisection after the growth) on the same path: the
        // growth's first feasible duration is up to twice the least, and a loop of G F[0,d]
        // visits that doubling made longer than d may fit with the least ones.
        ConvexStage::Options least = co;
        least.minimal_durations = true;
        least.time_budget = std::max(1e-3, std::min(remaining(), retime_budget));
        t = Clock::now();
        const ConvexStage::Result tight = convex.Solve(path, least, options_.stop);
        st.convex_seconds += Since(t);
        st.convex_lp_solves += tight.lp_solves;
        st.convex_milp_solves += tight.milp_solves;
        if (tight.success() && meets_time_bounds(tight.plan)) {
          it.deepest_cell = path.size() - 1;
          return accept({tight.plan, tight.verification}, "convex",
                        "feasible (convex stage with the least durations: " + std::to_string(tight.lp_solves) + " LPs)",
                        "plan found by the convex stage (least durations) and verified: ");
        }
      }
      if (lp_missed && retime(lp.plan)) return accept_horizon(searches);
      if (lp.success() && !lp_missed) {
        it.deepest_cell = path.size() - 1;
        return accept({lp.plan, lp.verification}, "convex",
                      "feasible (convex stage: " + std::to_string(lp.lp_solves) + " LPs, " + std::to_string(lp.seconds) + " s)",
                      "plan found by the convex stage and verified: ");
      }
      if (stopped()) return on_stop();
      if (check_pending && lp.status == ConvexStage::Status::kTimeout && remaining() > 0 &&
          check_emptiness(Need::kNeeded)) {
        it.outcome = "proof found (after the convex stage's share of the time)";
        it.elapsed = Since(start);
        if (progress_) progress_(it);
        return infeasible_by_proof();
      }
      if (lp.status == ConvexStage::Status::kInfeasible && constant_noise && lp.failed_cell >= 0) {
        // Exact for the durations tried: the LP without disjunctive constraints (or the MILP of
        // the disjunctions, trajopt.h) has no solution.
        st.iterations = searches;
        it.deepest_cell = lp.failed_cell - 1;
        if (lp.only_loop_failed || lp.failed_cell >= path.size()) {
          planner->Block(Counterexample::ExactLasso(proposed));
          failed_lassos.insert({path.required, path.loop});
          hard_lassos.insert(key);
          it.outcome = "lasso blocked by the convex stage (" + lp.message + ")";
        } else {
          planner->Block(Counterexample::Prefix(proposed, first_cell[lp.failed_cell]));
          it.outcome = "prefix blocked at cell " + std::to_string(lp.failed_cell) + " by the convex stage";
        }
        ++st.blocked;
        ++st.convex_blocked;
        it.elapsed = Since(start);
        if (progress_) progress_(it);
        continue;
      }
      if (remaining() <= 0) return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) + " s reached in the convex stage");
      convex_note = lp_missed ? "convex stage's plan misses the time bounds (" + last_miss + "); "
                              : std::string("convex stage ") + ToString(lp.status) + ": " + lp.message + "; ";
    }

    FeasibilitySearch::Options so = search_options(schedule.failures(key));
    so.restart = restart_pending;
    so.seed = options_.seed + static_cast<std::uint64_t>(iteration);
    so.time_budget = std::max(1e-3, remaining());
    t = Clock::now();
    FeasibilitySearch::Result found = search.Search(path, so, options_.stop);
    st.search_seconds += Since(t);
    st.iterations = searches;
    st.tree_nodes += found.vertices;

    // A plan that misses a time bound: every cell reached, the lasso is what failed.
    const bool found_ok = found.success() && meets_time_bounds(found.plan);
    const bool found_missed = found.success() && !found_ok;
    if (found_missed) convex_note += "plan misses the time bounds (" + last_miss + "); ";
    if (found_missed && retime(found.plan)) return accept_horizon(searches);
    it.deepest_cell = found_missed ? path.size() - 1 : found.deepest_cell;
    it.vertices = found.vertices;
    it.success = found_ok;

    if (found_ok)
      return accept({found.plan, found.verification}, "sparse_rrt",
                    convex_note + (found.margin_fallback ? "feasible (without the noise margin)" : "feasible"),
                    "plan found and verified: ");
    if (found.status == FeasibilitySearch::Status::kStopped) return on_stop();
    if (found.status == FeasibilitySearch::Status::kTimeout || remaining() <= 0) {
      it.outcome = "time limit";
      it.elapsed = Since(start);
      if (progress_) progress_(it);
      return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) +
                                          " s reached while searching an abstract path of " + std::to_string(path.size()) +
                                          " cells (deepest cell reached: " + std::to_string(found.deepest_cell) + ")");
    }
    // Counterexample: the exact lasso when only the loop failed, else the prefix up to the
    // first cell that was not reached.
    // Indices are mapped back from the merged cells to the proposed path's cells.
    if (st.blocked == 0 && check_emptiness()) {
      it.outcome = "proof found";
      it.elapsed = Since(start);
      if (progress_) progress_(it);
      return infeasible_by_proof();
    }
    const int failed = found_missed ? path.size() : found.deepest_cell + 1;
    // A failed Sparse-RRT search is no proof, and since blocks are on merged required sets a
    // block excludes every labelling of this search problem: the same merged path is searched
    // again first (new seeds; the tree grows on, or restarts on the schedule's Luby runs),
    // until its round's searches are used up (kSearchAttempts in the first round).
    const bool round_over = schedule.Failed(key);
    const int failures = schedule.failures(key);
    int& loop_streak = loop_only_failures[key];
    loop_streak = found.only_loop_failed ? loop_streak + 1 : 0;
    const bool attempts_left = !round_over && remaining() > 0;
    // Every cell reached and the loop not closed, search after search: the tree grows on, but
    // another seed rarely closes that loop; the refined path's convex cells often do (a
    // closed-loop patrol: 20 such searches, then solved on the refined path). So after
    // kLoopOnlyFailuresBeforeRefining of them in a row the refinement is asked at once; if it
    // fails the searches go on.
    const bool loop_stuck = found.only_loop_failed && loop_streak == kLoopOnlyFailuresBeforeRefining;
    // The same merged path is proposed again for the next search.
    auto search_again = [&] {
      first_proposal = proposed;
      it.outcome = convex_note + "not reached (deepest cell " + std::to_string(found.deepest_cell) +
                   "); searched again";
      it.elapsed = Since(start);
      if (progress_) progress_(it);
    };
    // The refinement waits until the path had kRefineAfterSearches searches (at the end of a
    // round), or its loop is stuck.
    const bool refine_now = loop_stuck || (round_over && failures >= options_.refine_after_searches);
    if (attempts_left && !loop_stuck) {
      search_again();
      continue;
    }
    if (refine_now && remaining() > 0) {
      // Before the coarse path is blocked (its searches are used up), or when its loop is stuck:
      // refine the non-convex cells up to the failure (a set of split subformulas is asked once
      // only). Not at the first failure: a failed Sparse-RRT search is often luck, and a later
      // seed succeeds on the coarse cells (the closed-loop quadrotor: at its 11th search),
      // where a refinement only costs.
      internal::FailureRefinement::Settings rs;
      rs.convex_stage = options_.convex_stage;
      rs.disjunctions = options_.disjunctions;
      rs.milp_solver = options_.milp_solver;
      rs.search = search_options(failures);
      rs.seed = so.seed ^ 0x5851f42d4c957f2dULL;
      rs.time_budget = std::max(1e-3, remaining());
      rs.emptiness_cpu_seconds = std::max(1.0, 0.1 * options_.time_limit);
      using RK = internal::FailureRefinement::Outcome::Kind;
      internal::FailureRefinement::Outcome ro =
          refinement.Try(path, found.only_loop_failed ? path.size() : failed, rs, options_.stop);
      if (ro.kind != RK::kNotTried) {
        ++st.refinements;
        st.emptiness_seconds += ro.emptiness_seconds;
        st.convex_seconds += ro.convex_seconds;
        st.search_seconds += ro.search_seconds;
        st.convex_plans += ro.convex_plans;
        st.convex_lp_solves += ro.convex_lp_solves;
        st.convex_milp_solves += ro.convex_milp_solves;
        if (ro.convex_milp_solves > 0) st.convex_program = "milp";
        else if (ro.convex_plans > 0 && st.convex_program.empty()) st.convex_program = "lp";
        st.tree_nodes += ro.tree_nodes;
      }
      const bool ro_ok = ro.kind == RK::kSolved && meets_time_bounds(ro.plan);
      if (ro.kind == RK::kSolved && !ro_ok && retime(ro.plan)) return accept_horizon(searches);
      if (ro_ok)
        return accept({ro.plan, ro.verification}, ro.stage == "convex" ? "convex" : "sparse_rrt",
                      convex_note + "not reached (deepest cell " + std::to_string(found.deepest_cell) +
                          "); feasible on the refined path (" + std::to_string(ro.refined_cells) + " convex cells, " +
                          ro.stage + ")",
                      "plan found on a refined path and verified: ", &*ro.coarse);
      if (ro.kind == RK::kProof) {
        result.proof = ro.proof;
        result.proof_detail = ro.proof_detail;
        it.outcome = "proof found by refinement";
        it.elapsed = Since(start);
        if (progress_) progress_(it);
        return infeasible_by_proof();
      }
      if (stopped()) return on_stop();
      if (ro.kind != RK::kNotTried) convex_note += "refinement: " + ro.message + "; ";
      if (attempts_left && remaining() > 0) {
        search_again();
        continue;
      }
    }
    // The round is over: a soft block, which carries the path's effort and is retried when
    // BMC runs out of paths (synthesis/retry_schedule.h).
    const std::string effort = " (soft, after " + std::to_string(failures) + " searches)";
    if (found.only_loop_failed || failed >= path.size()) {
      schedule.AddSoftBlock(key, planner->BlockSoft(Counterexample::ExactLasso(proposed)));
      failed_lassos.insert({path.required, path.loop});
      it.outcome = convex_note + "lasso blocked (loop not closed)" + effort;
    } else {
      schedule.AddSoftBlock(key, planner->BlockSoft(Counterexample::Prefix(proposed, first_cell[failed])));
      it.outcome = convex_note + "prefix blocked at cell " + std::to_string(failed) + effort;
    }
    ++st.blocked;
    it.elapsed = Since(start);
    if (progress_) progress_(it);
  }
}

}  // namespace idprtl
