#pragma once
// The proof beside the search (docs/anytime_search.md, "Threads"): the unbounded emptiness
// check (emptiness.h: the abstraction's emptiness and the covariance lower bound) on a thread
// of its own, while the synthesizer's BMC and feasibility search go on. When it proves the
// problem infeasible it raises a flag, which the synthesizer's stop flag watches, so that a
// running search or Z3 check ends within milliseconds and the proof is reported.
//
// The synthesizer never races on what the check returns: a plan never depends on it. It waits
// for the result where it needs one to go on (BMC exhausted before any counterexample) and
// otherwise only asks whether a proof has been found.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "idprtl/emptiness.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

class ProofThread {
 public:
  /// Starts CheckEmptiness(problem, options) after `delay` (at once when Wait is called, or
  /// never when the object is destroyed first: a quick solve pays for no check); options.stop
  /// is replaced by the thread's own flag (raised by the destructor). `proved`, if not null, is
  /// set when the check ends with kEmpty. `problem` must outlive the object.
  ProofThread(const Problem& problem, EmptinessOptions options, std::atomic<bool>* proved,
              std::chrono::milliseconds delay = std::chrono::milliseconds(0));
  /// Stops the check (within milliseconds, also inside Z3) and joins.
  ~ProofThread();
  ProofThread(const ProofThread&) = delete;
  ProofThread& operator=(const ProofThread&) = delete;

  /// The check has ended (a result, or an error kept for Wait()).
  bool done() const { return done_.load(); }
  /// True iff the check has ended with a proof (kEmpty).
  bool proved() const { return done() && result_ && result_->status == EmptinessResult::Status::kEmpty; }
  /// Waits for the result, or until `stop` (may be null) is raised: then nullopt. Rethrows
  /// an error of the check other than Interrupted.
  std::optional<EmptinessResult> Wait(const std::atomic<bool>* stop);
  /// Seconds the check ran (so far, or in all).
  double seconds() const;

 private:
  void Launch();  // starts the thread (once; the solve's thread or the poll service's)
  void Run();

  const Problem& problem_;
  EmptinessOptions options_;
  std::atomic<bool> end_{false};
  std::atomic<bool> done_{false};
  std::atomic<bool>* proved_;
  std::optional<EmptinessResult> result_;
  std::exception_ptr error_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<double> seconds_{-1.0};
  std::uint64_t poll_ = 0;  // the delayed start's PollService registration (0: none)
  std::mutex mutex_;
  std::condition_variable finished_;
  std::thread thread_;
};

/// The number of threads Synthesizer::Options::threads = 0 means: the hardware's, at most 4.
int AutomaticThreads();

}  // namespace idprtl::internal
