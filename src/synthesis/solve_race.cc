// Coupled robots with two or more threads: the decomposition (synthesis/decomposition.h) and
// the joint solve race (docs/decomposition.md, "The race with the joint solve").
//
// Where robots interact (coupling conjuncts, e.g. pairwise separation), neither way wins on
// every problem: the groups' plans combine and verify, or are repaired, on some teams (8
// separated robots of one layout: 2.45 s by groups, 6.2 s jointly), and the joint solve is
// far quicker on others (12 robots: the repair of the combined plan, 724 cells over 755 steps,
// fails after 18 s, where the joint solve takes 5 s). Run one after the other, the slower one
// costs its time before the other starts. So both start at once, each with half the threads:
// the first decisive answer (a verified plan, or a proof) is reported, and stops the other.
// A decomposition without an answer (a group unknown, a combined plan that neither verifies
// nor is repaired) leaves the joint solve to go on alone.
//
// The joint solve is a second Synthesizer on the same problem with the decomposition off; its
// own proof (the emptiness check, and the proof thread when it has two threads) is the whole
// problem's proof; it skips only the emptiness run before its first proposal, which a team's
// product does not finish within its second (synthesizer.cc). Each of the two gives
// the same answer at the same seed as alone; which of them comes first can depend on the
// machine's load, so the same seed can give either plan (both verified). With one thread the
// solve stays sequential and deterministic.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "idprtl/synthesis.h"
#include "synthesis/deadline_stop.h"
#include "synthesis/decomposition.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// An answer that more time cannot change: a plan (verified before it is returned) or a proof.
bool Decisive(const Synthesizer::Result& r) {
  return r.status == Synthesizer::Status::kInfeasible || (r.success() && r.plan);
}

}  // namespace

Synthesizer::Result Synthesizer::SolveRace(const internal::Decomposition& d, std::string* note) {
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit));
  enum Winner { kNone, kJoint, kGroups };
  std::atomic<int> winner{kNone};
  std::atomic<bool> stop_joint{false}, stop_groups{false};
  // options_.stop is the round's flag (the caller's, or the time limit); each side also stops
  // when the other has won.
  internal::DeadlineStop joint_stop(options_.stop, deadline, &stop_joint);
  internal::DeadlineStop groups_stop(options_.stop, deadline, &stop_groups);
  std::mutex mutex;  // one progress line at a time
  const std::function<void(const Iteration&)> report = [&](const Iteration& it) {
    std::lock_guard<std::mutex> lock(mutex);
    progress_(it);
  };

  const int group_threads = std::max(1, threads_ / 2);
  Options jo = options_;
  jo.decompose = false;
  jo.threads = std::max(1, threads_ - group_threads);
  jo.stop = joint_stop.flag();
  Synthesizer joint(problem_, jo);
  joint.skip_upfront_emptiness_ = true;
  if (progress_)
    joint.progress_ = [&](const Iteration& it) {
      Iteration copy = it;
      copy.path = "joint solve: " + it.path;
      report(copy);
    };
  std::optional<Result> joint_result;
  std::exception_ptr joint_failure, groups_failure;
  std::thread joint_thread([&] {
    try {
      Result r = joint.SolveRound();
      int none = kNone;
      if (Decisive(r) && winner.compare_exchange_strong(none, kJoint)) stop_groups = true;
      joint_result = std::move(r);
    } catch (...) {
      joint_failure = std::current_exception();
      stop_groups = true;
    }
  });

  Options go = options_;
  go.stop = groups_stop.flag();
  internal::DecompositionOutcome o;
  try {
    o = internal::SolveByDecomposition(problem_, d, go, options_.time_limit, group_threads,
                                       progress_ ? report : std::function<void(const Iteration&)>(),
                                       /*joint_beside=*/true);
    int none = kNone;
    if (o.result && Decisive(*o.result) && winner.compare_exchange_strong(none, kGroups)) stop_joint = true;
  } catch (...) {
    groups_failure = std::current_exception();
    stop_joint = true;
  }
  // The decomposition's reason, unless the joint solve, an interrupt or the time limit stopped it.
  const bool round_stopped = options_.stop && options_.stop->load();
  if (winner.load() != kGroups && !groups_failure && !o.result && !stop_groups.load() && !round_stopped) {
    *note = o.note;
    if (progress_) {
      Iteration it;
      it.path = "decomposition into " + std::to_string(d.groups()) + " groups";
      it.outcome = o.note + "; the joint solve goes on";
      it.elapsed = Since(start);
      report(it);
    }
  }
  joint_thread.join();
  if (groups_failure) std::rethrow_exception(groups_failure);
  if (joint_failure) std::rethrow_exception(joint_failure);

  Result result;
  if (winner.load() == kGroups) {
    result = std::move(*o.result);  // (its closed-loop estimates: SolveRound's finish)
  } else {
    result = std::move(*joint_result);  // (decomposed stays false: the joint solve's own)
    // Neither decided: the joint solve ran to the round's stop, whose reason is the round's
    // (its own flag watches the round's, so it would say "interrupted" at the time limit).
    if (!Decisive(result) && options_.stop && options_.stop->load() && stop_reason_) result.message = stop_reason_();
  }
  result.statistics.decomposition_groups = d.groups();
  result.statistics.total_seconds = Since(start);
  return result;
}

}  // namespace idprtl
