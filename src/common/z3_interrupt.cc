#include "common/z3_interrupt.h"

#include <chrono>
#include <optional>

#include "common/poll_service.h"

namespace idprtl::internal {

void NoZ3CtrlC(z3::params* params) { params->set("ctrl_c", false); }

z3::solver MakeSolver(z3::context& ctx, bool simple) {
  z3::solver s = simple ? z3::solver(ctx, z3::solver::simple()) : z3::solver(ctx);
  z3::params p(ctx);
  NoZ3CtrlC(&p);
  s.set(p);
  return s;
}

// The poll service (common/poll_service.h) calls Z3_interrupt with its lock held, and a guard
// removes its callback under that lock before its context goes, so a context is never
// interrupted after its guard is gone.
Z3InterruptGuard::Z3InterruptGuard(z3::context& ctx, const std::atomic<bool>* stop) {
  if (!stop) return;
  const Z3_context c = ctx;
  poll_ = PollService::Add(PollService::Clock::now(), [c, stop](PollService::Clock::time_point now) {
    if (stop->load(std::memory_order_relaxed)) Z3_interrupt(c);
    return std::optional(now + std::chrono::milliseconds(kPollMilliseconds));
  });
}

Z3InterruptGuard::~Z3InterruptGuard() { PollService::Remove(poll_); }

}  // namespace idprtl::internal
