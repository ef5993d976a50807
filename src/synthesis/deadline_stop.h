#pragma once
// The time limit as a stop flag (private to the synthesizer). Every long computation of a
// solve polls one stop flag (idprtl/interrupt.h): Z3 checks through their watcher, CLP's and
// GLPK's simplex, the search. The synthesizer checks its time limit only between stages, so
// a single long Z3 check or LP could run far past it (the belief stepping stones: 447 s of a
// 60 s limit). A DeadlineStop raises its own flag when the caller's flag is raised or when the
// deadline passes, whichever comes first; the synthesizer hands that flag down instead of the
// caller's, and tells the two apart by the caller's flag. A third source may raise it too: the
// proof thread's flag (synthesis/proof_thread.h), when a proof ends the solve.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace idprtl::internal {

class DeadlineStop {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kPoll{5};

  DeadlineStop(const std::atomic<bool>* caller, Clock::time_point deadline,
               const std::atomic<bool>* also = nullptr)
      : caller_(caller), also_(also), deadline_(deadline), thread_([this] { Watch(); }) {}
  ~DeadlineStop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  DeadlineStop(const DeadlineStop&) = delete;
  DeadlineStop& operator=(const DeadlineStop&) = delete;

  /// Raised once the caller's flag is raised or the deadline has passed.
  const std::atomic<bool>* flag() const { return &raised_; }
  /// True iff the caller raised its flag (an interrupt, not the deadline).
  bool caller_raised() const { return caller_ && caller_->load(); }

 private:
  void Watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      if (caller_raised() || (also_ && also_->load()) || Clock::now() >= deadline_) {
        raised_ = true;
        return;
      }
      const Clock::time_point next = std::min(deadline_, Clock::now() + kPoll);
      wake_.wait_until(lock, next, [this] { return done_; });
    }
  }

  const std::atomic<bool>* caller_;
  const std::atomic<bool>* also_;
  const Clock::time_point deadline_;
  std::atomic<bool> raised_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;  // last: starts after the members it reads
};

}  // namespace idprtl::internal
