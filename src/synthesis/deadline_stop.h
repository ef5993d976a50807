#pragma once
// The time limit as a stop flag (private to the synthesizer). Every long computation of a
// solve polls one stop flag (idprtl/interrupt.h): Z3 checks through their watcher, CLP's and
// GLPK's simplex, the search. The synthesizer checks its time limit only between stages, so
// a single long Z3 check or LP could run far past it (the belief stepping stones: 447 s of a
// 60 s limit). A DeadlineStop raises its own flag when the caller's flag is raised or when the
// deadline passes, whichever comes first; the synthesizer hands that flag down instead of the
// caller's, and tells the two apart by the caller's flag. A third source may raise it too: the
// proof thread's flag (synthesis/proof_thread.h), when a proof ends the solve.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>

#include "common/poll_service.h"

namespace idprtl::internal {

/// Polled by the poll service (common/poll_service.h) every kPoll while it has a flag to
/// watch, else once, at the deadline: no thread of its own.
class DeadlineStop {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::chrono::milliseconds kPoll{5};

  DeadlineStop(const std::atomic<bool>* caller, Clock::time_point deadline,
               const std::atomic<bool>* also = nullptr)
      : caller_(caller), also_(also), deadline_(deadline) {
    const Clock::time_point now = Clock::now();
    if (Due(now)) {
      raised_ = true;
      return;
    }
    poll_ = PollService::Add(Next(now), [this](Clock::time_point t) -> std::optional<Clock::time_point> {
      if (!Due(t)) return Next(t);
      raised_ = true;
      return std::nullopt;
    });
  }
  ~DeadlineStop() { PollService::Remove(poll_); }
  DeadlineStop(const DeadlineStop&) = delete;
  DeadlineStop& operator=(const DeadlineStop&) = delete;

  /// Raised once the caller's flag is raised or the deadline has passed.
  const std::atomic<bool>* flag() const { return &raised_; }
  /// True iff the caller raised its flag (an interrupt, not the deadline).
  bool caller_raised() const { return caller_ && caller_->load(); }

 private:
  bool Due(Clock::time_point now) const { return caller_raised() || (also_ && also_->load()) || now >= deadline_; }
  Clock::time_point Next(Clock::time_point now) const {
    return caller_ || also_ ? std::min(deadline_, now + kPoll) : deadline_;
  }

  const std::atomic<bool>* caller_;
  const std::atomic<bool>* also_;
  const Clock::time_point deadline_;
  std::atomic<bool> raised_{false};
  std::uint64_t poll_ = 0;
};

}  // namespace idprtl::internal
