#pragma once
// Interrupting Z3 from a stop flag (private to the library; idprtl/interrupt.h).
//
// Z3 4.8's check() installs its own SIGINT handler for the duration of the check (solver
// parameter `ctrl_c`, on by default): a Ctrl-C then cancels the check ("canceled") and never
// reaches the program's handler, so the stop flag stays down and the canceled check looks like
// a Z3 failure. Every solver of the library therefore sets `ctrl_c` false (NoZ3CtrlC), and a
// Z3InterruptGuard turns a raised stop flag into Z3_interrupt calls on its context instead.

#include <z3++.h>

#include <atomic>
#include <cstdint>

namespace idprtl::internal {

/// Sets `ctrl_c` false in `params` (to be given to a solver with solver.set(params)).
void NoZ3CtrlC(z3::params* params);
/// A solver of `ctx` with `ctrl_c` false: z3::solver::simple() (`simple` true) or the default.
z3::solver MakeSolver(z3::context& ctx, bool simple);

/// While it lives, the poll service's thread (one for the process) calls Z3_interrupt on `ctx` every
/// kPollMilliseconds once *stop is raised, so that a check running at that moment, or one
/// started later, ends soon with `unknown` ("canceled") or a z3::exception. The caller tells
/// that outcome from a failure by the flag (StopRaised). With `stop` null it does nothing.
/// Declare it after the context it watches (it must go first). Not copyable.
class Z3InterruptGuard {
 public:
  static constexpr int kPollMilliseconds = 5;
  Z3InterruptGuard(z3::context& ctx, const std::atomic<bool>* stop);
  ~Z3InterruptGuard();
  Z3InterruptGuard(const Z3InterruptGuard&) = delete;
  Z3InterruptGuard& operator=(const Z3InterruptGuard&) = delete;

 private:
  std::uint64_t poll_ = 0;  // its PollService registration (0: none)
};

}  // namespace idprtl::internal
