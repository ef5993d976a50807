// Tests of cancellation (idprtl/interrupt.h): a stop flag raised from another thread ends the
// emptiness check inside Z3, a CLP or GLPK simplex, BMC and a whole solve, as Interrupted or as
// `unknown` / "interrupted", never as a Z3 or solver error. The latencies are measured by
// tests/python/test_sigint.py (docs/python.md); here the bound is a generous 5 s.

#include "idprtl/interrupt.h"

#include <gtest/gtest.h>
#include <z3++.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "common/poll_service.h"
#include "common/z3_interrupt.h"
#include "synthesis/deadline_stop.h"
#include "idprtl/bmc.h"
#include "idprtl/emptiness.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "test_util.h"
#include "trajopt/sparse_lp.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;
using testing::SourcePath;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Raises `flag` after `seconds` on its own thread; the time it was raised is kept.
class RaiseLater {
 public:
  RaiseLater(std::atomic<bool>* flag, double seconds)
      : thread_([this, flag, seconds] {
          std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
          raised_at_ = Clock::now();
          flag->store(true);
        }) {}
  ~RaiseLater() { Join(); }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  Clock::time_point raised_at() {
    Join();
    return raised_at_;
  }

 private:
  Clock::time_point raised_at_;
  std::thread thread_;
};

Problem Slow() { return LoadSpec(SourcePath("tests/data/specs/sigint_narrow_passages.yaml")); }

TEST(Interrupted, IsNoRuntimeErrorSoThatSolverFailureHandlersDoNotTakeIt) {
  EXPECT_FALSE((std::is_base_of_v<std::runtime_error, Interrupted>));
  EXPECT_STREQ(Interrupted().what(), "interrupted");
  std::atomic<bool> flag{false};
  EXPECT_NO_THROW(ThrowIfStopRaised(&flag));
  EXPECT_NO_THROW(ThrowIfStopRaised(nullptr));
  flag.store(true);
  EXPECT_THROW(ThrowIfStopRaised(&flag), Interrupted);
}

// The pigeonhole formula (pigeons + 1 into `holes` holes): hard for Z3's SAT core (minutes
// for 10 holes).
void AddPigeonhole(z3::context& ctx, z3::solver& s, int holes) {
  std::vector<std::vector<z3::expr>> in;
  for (int p = 0; p <= holes; ++p) {
    in.emplace_back();
    z3::expr_vector some(ctx);
    for (int h = 0; h < holes; ++h) {
      in[p].push_back(ctx.bool_const(("p" + std::to_string(p) + "h" + std::to_string(h)).c_str()));
      some.push_back(in[p][h]);
    }
    s.add(z3::mk_or(some));
  }
  for (int h = 0; h < holes; ++h)
    for (int p = 0; p <= holes; ++p)
      for (int q = p + 1; q <= holes; ++q) s.add(!in[p][h] || !in[q][h]);
}

TEST(Z3InterruptGuard, AFlagRaisedDuringACheckEndsItUnknownSoon) {
  z3::context ctx;
  std::atomic<bool> stop{false};
  internal::Z3InterruptGuard guard(ctx, &stop);
  z3::solver s = internal::MakeSolver(ctx, /*simple=*/true);
  AddPigeonhole(ctx, s, 10);
  RaiseLater raise(&stop, 0.2);
  const Clock::time_point start = Clock::now();
  const z3::check_result r = s.check();
  ASSERT_GT(Since(start), 0.15) << "the check ended before the flag was raised";
  EXPECT_EQ(r, z3::unknown);
  EXPECT_LT(Since(raise.raised_at()), 5.0);
}

TEST(Z3InterruptGuard, WithoutAFlagItDoesNothing) {
  z3::context ctx;
  internal::Z3InterruptGuard guard(ctx, nullptr);
  z3::solver s = internal::MakeSolver(ctx, /*simple=*/false);
  AddPigeonhole(ctx, s, 4);
  EXPECT_EQ(s.check(), z3::unsat);
}

TEST(CheckEmptiness, AFlagRaisedDuringTheCheckThrowsInterruptedNotAZ3Error) {
  const Problem pb = Slow();
  // Uninterrupted, the check of this spec takes 0.42 s (26 Z3 checks) on an idle machine of
  // 2026. Raised at 0.1 s, it must end with Interrupted.
  std::atomic<bool> stop{false};
  EmptinessOptions eo;
  eo.stop = &stop;
  RaiseLater raise(&stop, 0.1);
  try {
    CheckEmptiness(pb, eo);
    ADD_FAILURE() << "the check ended before the flag was raised; the spec is no longer slow enough";
  } catch (const Interrupted&) {
    EXPECT_LT(Since(raise.raised_at()), 5.0);
  }
}

TEST(CheckEmptiness, ARaisedFlagStopsEveryCallAtOnce) {
  const Problem pb = Slow();
  std::atomic<bool> stop{true};
  EmptinessOptions eo;
  eo.stop = &stop;
  EXPECT_THROW(CheckEmptiness(pb, eo), Interrupted);
  ShortestRunOptions so;
  so.stop = &stop;
  EXPECT_THROW(ShortestRunBound(pb, so), Interrupted);
}

TEST(DiscretePlanner, ARaisedFlagGivesUnknownInterrupted) {
  const Problem pb = Slow();
  std::atomic<bool> stop{true};
  DiscretePlanner::Options o;
  o.explicit_first_path = false;  // straight to Z3
  o.stop = &stop;
  DiscretePlanner planner(pb, o);
  const DiscretePlanner::Result r = planner.Next();
  EXPECT_EQ(r.status, DiscretePlanner::Status::kUnknown);
  EXPECT_EQ(r.message, "interrupted");
}

// A random LP (rows of positive coefficients, maximize the sum of x in [0, 1]) that needs
// more than GLPK's slice of iterations (0.05-0.15 s per solve).
internal::SparseLp BigLp(int rows, int cols) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coef(0.1, 1.0);
  std::uniform_int_distribution<int> col(0, cols - 1);
  internal::SparseLp lp;
  lp.objective = -Eigen::VectorXd::Ones(cols);
  lp.col_lower = Eigen::VectorXd::Zero(cols);
  lp.col_upper = Eigen::VectorXd::Ones(cols);
  for (int i = 0; i < rows; ++i) {
    const int r = lp.AddRow(-std::numeric_limits<double>::infinity(), 0.2 * cols / rows);
    std::vector<char> used(cols, 0);
    for (int k = 0; k < 12; ++k) {
      const int j = col(rng);
      if (used[j]) continue;
      used[j] = 1;
      lp.Add(r, j, coef(rng));
    }
  }
  return lp;
}

TEST(SolveSparseLp, ARaisedFlagEndsTheSimplexWithInterruptedAndCachesNothing) {
  const internal::SparseLp lp = BigLp(400, 400);
  for (auto solver : {internal::SparseLpSolver::kClp, internal::SparseLpSolver::kGlpk}) {
    SCOPED_TRACE(solver == internal::SparseLpSolver::kClp ? "clp" : "glpk");
    // Without the flag: optimal (the answer the flag must not change when it stays down).
    std::atomic<bool> down{false};
    const internal::SparseLpResult plain = internal::SolveSparseLp(lp, solver, nullptr, &down);
    ASSERT_EQ(plain.status, internal::SparseLpStatus::kOptimal);
    const internal::SparseLpResult no_flag = internal::SolveSparseLp(lp, solver);
    ASSERT_EQ(no_flag.status, internal::SparseLpStatus::kOptimal);
    EXPECT_NEAR(plain.objective, no_flag.objective, 1e-6 * std::abs(no_flag.objective));
    // Raised before: CLP stops at the end of its first iteration, GLPK after its first slice
    // of iterations (this LP needs more).
    std::atomic<bool> up{true};
    internal::SparseLpCache cache;
    EXPECT_THROW(internal::SolveSparseLp(lp, solver, &cache, &up), Interrupted);
    // Nothing interrupted was kept: the same LP with the flag down is solved, not looked up.
    const internal::SparseLpResult again = internal::SolveSparseLp(lp, solver, &cache, &down);
    EXPECT_EQ(again.status, internal::SparseLpStatus::kOptimal);
    EXPECT_EQ(cache.hits(), 0);
  }
}

// The poll service (common/poll_service.h): callbacks run at their due times, again when they
// ask for it, and never after Remove has returned.
TEST(PollService, CallbacksRunWhenDueAndNeverAfterRemove) {
  using PS = internal::PollService;
  std::atomic<int> once{0}, repeated{0};
  const Clock::time_point start = Clock::now();
  std::atomic<double> once_at{-1.0};
  PS::Add(start + std::chrono::milliseconds(30), [&](PS::Clock::time_point) {
    once_at = Since(start);
    ++once;
    return std::optional<PS::Clock::time_point>();
  });
  const std::uint64_t id = PS::Add(start, [&](PS::Clock::time_point now) {
    ++repeated;
    return std::optional(now + std::chrono::milliseconds(2));
  });
  while (once.load() == 0 && Since(start) < 5.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(once.load(), 1);
  EXPECT_GE(once_at.load(), 0.03);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  PS::Remove(id);
  const int after_remove = repeated.load();
  EXPECT_GE(after_remove, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(repeated.load(), after_remove);
  EXPECT_EQ(once.load(), 1);  // done: it never ran again
  PS::Remove(id);             // (removing twice, or a done one, is nothing)
  PS::Remove(0);
}

TEST(DeadlineStop, RaisesAtItsDeadlineOrOnTheCallersOrTheOtherFlag) {
  using DS = internal::DeadlineStop;
  {
    const Clock::time_point start = Clock::now();
    DS stop(nullptr, start + std::chrono::milliseconds(40));
    EXPECT_FALSE(stop.flag()->load());
    while (!stop.flag()->load() && Since(start) < 5.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_GE(Since(start), 0.04);
    EXPECT_TRUE(stop.flag()->load());
    EXPECT_FALSE(stop.caller_raised());
  }
  {
    std::atomic<bool> caller{false}, other{false};
    DS stop(&caller, Clock::now() + std::chrono::hours(1), &other);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_FALSE(stop.flag()->load());
    RaiseLater raise(&caller, 0.01);
    const Clock::time_point t = raise.raised_at();
    while (!stop.flag()->load() && Since(t) < 5.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_TRUE(stop.flag()->load());
    EXPECT_TRUE(stop.caller_raised());
  }
  {
    std::atomic<bool> caller{false}, other{true};
    DS stop(&caller, Clock::now() + std::chrono::hours(1), &other);
    EXPECT_TRUE(stop.flag()->load());  // already raised: at once, not at the next poll
    EXPECT_FALSE(stop.caller_raised());
  }
  {
    std::atomic<bool> caller{false};
    DS stop(&caller, Clock::now() - std::chrono::seconds(1));
    EXPECT_TRUE(stop.flag()->load());
  }
}

// The threads of this process now (Linux: /proc/self/task).
int ThreadCount() {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    (void)entry;
    ++n;
  }
  return n;
}

// A quick solve runs on its caller's thread alone: its time limit and the proof thread's
// delayed start are the poll service's. Before, every solve started and joined a thread for
// its time limit, and with threads >= 2 another for the proof thread's delay (0.1-0.2 ms of a
// 0.4 ms solve on an idle machine, up to a scheduler tick each on a busy one).
TEST(Synthesizer, AQuickSolveStartsNoThreadOfItsOwn) {
  if (!std::filesystem::exists("/proc/self/task")) GTEST_SKIP() << "no /proc/self/task";
  const Problem pb = LoadSpec(SourcePath("specs/examples/reach_avoid.yaml"));
  // The poll service's thread, once for the process.
  { internal::DeadlineStop warm(nullptr, Clock::now() + std::chrono::hours(1)); }
  const int before = ThreadCount();
  for (const int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
    o.seed = 1;
    o.threads = threads;
    Synthesizer synth(pb, o);
    int most = 0, calls = 0;
    synth.set_progress([&](const Synthesizer::Iteration&) {
      most = std::max(most, ThreadCount());
      ++calls;
    });
    const Synthesizer::Result r = synth.Solve();
    ASSERT_EQ(r.status, Synthesizer::Status::kFeasible) << r.message;
    ASSERT_GT(calls, 0);
    EXPECT_EQ(most, before);
  }
}

TEST(Synthesizer, AFlagRaisedAtAnyOfTenMomentsGivesUnknownInterruptedNeverAnError) {
  const Problem pb = Slow();
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> moment(0.0, 2.0);
  for (int i = 0; i < 10; ++i) {
    const double at = moment(rng);
    SCOPED_TRACE("raised at " + std::to_string(at) + " s");
    std::atomic<bool> stop{false};
    Synthesizer::Options o = Synthesizer::Options::FromProblem(pb);
    o.time_limit = 60;
    o.stop = &stop;
    Synthesizer synth(pb, o);
    RaiseLater raise(&stop, at);
    const Synthesizer::Result r = synth.Solve();  // must not throw
    ASSERT_EQ(r.status, Synthesizer::Status::kUnknown) << r.message;
    EXPECT_EQ(r.message, "interrupted");
    EXPECT_LT(Since(raise.raised_at()), 5.0);
  }
}

}  // namespace
}  // namespace idprtl
