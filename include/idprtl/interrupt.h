#pragma once
// Cancellation. A long computation given a stop flag (Synthesizer::Options::stop,
// EmptinessOptions::stop, ShortestRunOptions::stop, DiscretePlanner::Options::stop,
// SimulateOptions::stop) polls it, and makes Z3 and the LP solvers poll it too; once it is
// raised (by a SIGINT handler, another thread, ...) the call ends soon.
//
// The synthesizer reports an interrupted solve as `unknown` with the message "interrupted"
// (never as an error); the lower-level calls that return a result to it throw Interrupted.

#include <atomic>
#include <exception>

namespace idprtl {

/// Thrown by the library calls that take a stop flag when it was raised during the call. Not a
/// std::runtime_error, so that a handler of a solver's failure does not take it for one.
class Interrupted : public std::exception {
 public:
  const char* what() const noexcept override { return "interrupted"; }
};

/// True iff `stop` is given and raised.
inline bool StopRaised(const std::atomic<bool>* stop) {
  return stop != nullptr && stop->load(std::memory_order_relaxed);
}

/// Throws Interrupted iff StopRaised(stop).
inline void ThrowIfStopRaised(const std::atomic<bool>* stop) {
  if (StopRaised(stop)) throw Interrupted();
}

}  // namespace idprtl
