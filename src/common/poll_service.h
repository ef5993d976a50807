#pragma once
// One thread for the process that runs short callbacks at their times (private to the
// library). The stop flags of a solve (synthesis/deadline_stop.h), the Z3 interrupts
// (common/z3_interrupt.h) and the proof thread's delayed start (synthesis/proof_thread.h) are
// polled here, so a solve starts and joins no thread of its own for them: a quick solve
// (0.4 ms on the OMPL peer's reach-avoid) paid 0.1-0.2 ms for two such threads on an idle
// machine, and up to a scheduler tick (4 ms) each where the cores were busy.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>

namespace idprtl::internal {

class PollService {
 public:
  using Clock = std::chrono::steady_clock;
  /// Called at (or soon after) its due time with the time now; returns its next due time, or
  /// nullopt when it is done (then it is removed). It runs on the service's thread with the
  /// service's lock held: it must be short, must not call Add or Remove, and must not throw
  /// (one that throws is removed).
  using Callback = std::function<std::optional<Clock::time_point>(Clock::time_point now)>;

  /// Registers `callback`, first due at `due`; returns its id (never 0).
  static std::uint64_t Add(Clock::time_point due, Callback callback);
  /// Removes a registration (nothing if it is done or `id` is 0). When Remove returns, the
  /// callback is not running and never runs again.
  static void Remove(std::uint64_t id);
};

}  // namespace idprtl::internal
