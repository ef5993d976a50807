// One round of Synthesizer::Solve (the statistical certificate's rounds wrap it,
// certified_solve.cc): the time limit as a stop flag, the decomposition of independent robots
// first (synthesis/decomposition.h; with coupling conjuncts and threads, racing the joint
// solve: solve_race.cc), then the CEGIS loop (SolveInto, synthesizer.cc) in the time left, and
// how an interrupt or a proof ends it.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "idprtl/deadline_proof.h"
#include "idprtl/emptiness.h"
#include "idprtl/interrupt.h"
#include "idprtl/plan.h"
#include "idprtl/steering.h"
#include "idprtl/synthesis.h"
#include "synthesis/deadline_stop.h"
#include "synthesis/decomposition.h"
#include "synthesis/proof_thread.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;

// Share of the time limit the decomposition may use (synthesis/decomposition.h); the joint
// solve gets the rest, and what the decomposition left, when it does not produce the answer.
constexpr double kDecompositionShare = 0.8;
// The proof of a missed deadline gets this share of the time limit, at most kDeadlineProofSeconds.
constexpr double kDeadlineProofShare = 0.1;
constexpr double kDeadlineProofSeconds = 2.0;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

Synthesizer::Synthesizer(const Problem& problem, const Options& options)
    : given_(problem),
      untimed_(problem.formula.IsTimed() ? std::make_unique<Problem>(UntimedProblem(problem)) : nullptr),
      problem_(untimed_ ? *untimed_ : problem),
      options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("Synthesizer::Options: " + error);
  threads_ = options_.threads > 0 ? options_.threads : internal::AutomaticThreads();
}

Synthesizer::~Synthesizer() = default;

// A timed formula: first the proof of a missed deadline (deadline_proof.h), a few LPs per step
// of the deadlines forced at position 0, on the exact timed problem, with a share of the time
// limit. True (and `result` the verdict) iff it proves the problem infeasible.
bool Synthesizer::ProveDeadlineMissed(Result* result) {
  const Clock::time_point start = Clock::now();
  DeadlineProofOptions o;
  o.stop = options_.stop;
  o.time_budget_seconds = std::max(0.05, std::min(kDeadlineProofSeconds, kDeadlineProofShare * options_.time_limit));
  const DeadlineProof p = ProveMissedDeadline(given_, o);
  result->statistics.emptiness_seconds += Since(start);
  if (progress_) {
    // What it tried, as a progress line of its own.
    Iteration it;
    it.path = "proof of a missed deadline (mean reachability)";
    std::ostringstream os;
    os.precision(3);
    os << (p.proved ? p.proof + ": " + p.proof_detail : p.message) << "; " << p.lp_solves << " LPs, " << p.seconds
       << " s";
    it.outcome = os.str();
    it.elapsed = Since(start);
    progress_(it);
  }
  if (!p.proved) return false;
  result->status = Status::kInfeasible;
  result->proof = p.proof;
  result->proof_detail = p.proof_detail;
  result->message = p.message;
  result->statistics.total_seconds = Since(start);
  return true;
}

// An Interrupted from below (the emptiness check, the shortest-run search, an LP of the
// convex stage) ends the solve as a raised flag seen between the stages does.
// The time limit is also a stop flag (deadline_stop.h): a stage that runs past it (one long Z3
// check or LP) ends there as an interrupt would, and is reported as the time limit.
Synthesizer::Result Synthesizer::SolveRound() {
  const Clock::time_point start = Clock::now();
  Result result;
  const std::atomic<bool>* caller = options_.stop;
  proof_raised_ = false;
  internal::DeadlineStop deadline(
      caller, start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit)),
      &proof_raised_);
  options_.stop = deadline.flag();
  const double time_limit = options_.time_limit;
  stop_reason_ = [&] {
    return deadline.caller_raised() ? std::string("interrupted")
                                    : "time limit of " + std::to_string(time_limit) + " s reached";
  };
  // Decomposition first (synthesis/decomposition.h): a verified combined plan, or a group's
  // proof, is the answer; otherwise the joint solve runs in the time left.
  int groups = 0;
  std::string decomposition_note;
  // Not for a timed formula: the groups would plan its untimed over-approximation, and the
  // combined plan must meet the time bounds (the joint solve's gate checks them).
  if (options_.decompose && !untimed_ && !options_.horizon_milp_only) {
    const internal::Decomposition d = internal::DetectDecomposition(problem_);
    if (d.decomposable()) {
      groups = d.groups();
      // Plan format 1.1: a closed-loop plan carries F and D (the joint solve's has them already).
      auto finish = [&](Result r) {
        if (r.plan && problem_.execution.closed_loop() && r.plan->estimates.empty()) AttachEstimates(problem_, &*r.plan);
        r.statistics.total_seconds = Since(start);
        r.statistics.other_seconds = std::max(0.0, r.statistics.total_seconds - r.statistics.StageSeconds());
        options_.stop = caller;
        stop_reason_ = nullptr;
        return r;
      };
      // Coupling conjuncts with threads: the decomposition races the joint solve
      // (synthesis/solve_race.cc), each with half the threads; the first answer is reported.
      if (threads_ >= 2 && d.coupling() > 0) {
        result = SolveRace(d, &decomposition_note);
        if (!result.success() && !decomposition_note.empty())
          result.message += " (after " + decomposition_note + ")";
        return finish(std::move(result));
      }
      // Otherwise a group's proof is the proof (decomposition.h), and every thread solves
      // groups; with one thread, the joint solve follows where the decomposition has no answer.
      internal::DecompositionOutcome o = internal::SolveByDecomposition(
          problem_, d, options_, kDecompositionShare * time_limit, threads_, progress_);
      if (o.result) return finish(std::move(*o.result));
      decomposition_note = o.note;
      options_.time_limit = std::max(0.01, time_limit - Since(start));
      if (progress_) {
        // The reason of the fallback, as a progress line of its own.
        Iteration it;
        it.path = "decomposition into " + std::to_string(groups) + " groups";
        it.outcome = decomposition_note + "; the joint solve follows";
        it.elapsed = Since(start);
        progress_(it);
      }
    }
  }
  try {
    if (!untimed_ || !ProveDeadlineMissed(&result)) {
      const double before = result.statistics.emptiness_seconds;  // the deadline proof's time
      result = SolveInto(&result);
      Statistics& st = result.statistics;
      st.total_seconds += before;
      st.other_seconds = std::max(0.0, st.total_seconds - st.StageSeconds());
    }
  } catch (const Interrupted&) {
    if (proof_thread_ && proof_thread_->proved()) {
      // The proof thread's flag stopped a stage: its proof is the verdict.
      const EmptinessResult proof = *proof_thread_->Wait(nullptr);
      result.status = Status::kInfeasible;
      result.proof = proof.proof;
      result.proof_detail = proof.proof_detail;
      result.message = proof.proof == "covariance-lower-bound"
                           ? "no belief of any plan can satisfy the formula (covariance lower bound)"
                           : "the abstraction has no run that satisfies the formula, of any length";
      if (untimed_)
        result.message += " (the untimed formula that the timed one implies: so none satisfies the timed one either)";
    } else {
      result.status = Status::kUnknown;
      // (With time bounds, the plans that missed them: SolveInto's note.)
      result.message = stop_reason_() + (untimed_ ? result.message : std::string());
    }
    result.plan.reset();
    result.statistics.total_seconds = Since(start);
  } catch (const SteeringUnavailable& e) {
    // Not a proof of anything: the continuous layer cannot run on this spec.
    result.status = Status::kUnknown;
    result.message = std::string("the continuous layer cannot run: ") + e.what();
    result.plan.reset();
    result.statistics.total_seconds = Since(start);
  }
  if (proof_thread_) {
    result.statistics.proof_thread_seconds = proof_thread_->seconds();
    proof_thread_.reset();  // stops the check if it still runs, and joins
  }
  options_.stop = caller;
  options_.time_limit = time_limit;
  stop_reason_ = nullptr;
  if (groups > 0) {
    result.statistics.decomposition_groups = groups;
    // (Not when the proof thread's proof ended the solve: the verdict is the proof's.)
    if (!result.success() && !proof_raised_) result.message += " (after " + decomposition_note + ")";
    result.statistics.total_seconds = Since(start);
  }
  return result;
}

}  // namespace idprtl
