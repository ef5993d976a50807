#include "common/z3_interrupt.h"

#include <chrono>
#include <condition_variable>
#include <list>
#include <mutex>
#include <thread>
#include <utility>

namespace idprtl::internal {
namespace {

// The watcher: one detached thread, started with the first guard that has a flag, that sleeps
// while no guard is registered. Z3_interrupt is called with the registry's mutex held, and a
// guard unregisters under it before its context goes, so a context is never interrupted after
// its guard is gone. (Leaked on purpose: the thread may still wait at exit.)
struct Watcher {
  std::mutex mu;
  std::condition_variable cv;
  std::list<std::pair<Z3_context, const std::atomic<bool>*>> guarded;

  void Loop() {
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      if (guarded.empty()) {
        cv.wait(lock);
        continue;
      }
      for (const auto& [ctx, stop] : guarded)
        if (stop->load(std::memory_order_relaxed)) Z3_interrupt(ctx);
      cv.wait_for(lock, std::chrono::milliseconds(Z3InterruptGuard::kPollMilliseconds));
    }
  }

  static Watcher& Get() {
    static Watcher* watcher = [] {
      auto* w = new Watcher;
      std::thread([w] { w->Loop(); }).detach();
      return w;
    }();
    return *watcher;
  }
};

}  // namespace

void NoZ3CtrlC(z3::params* params) { params->set("ctrl_c", false); }

z3::solver MakeSolver(z3::context& ctx, bool simple) {
  z3::solver s = simple ? z3::solver(ctx, z3::solver::simple()) : z3::solver(ctx);
  z3::params p(ctx);
  NoZ3CtrlC(&p);
  s.set(p);
  return s;
}

Z3InterruptGuard::Z3InterruptGuard(z3::context& ctx, const std::atomic<bool>* stop) : ctx_(ctx), stop_(stop) {
  if (!stop_) return;
  Watcher& w = Watcher::Get();
  std::lock_guard<std::mutex> lock(w.mu);
  w.guarded.emplace_back(ctx_, stop_);
  w.cv.notify_one();
}

Z3InterruptGuard::~Z3InterruptGuard() {
  if (!stop_) return;
  Watcher& w = Watcher::Get();
  std::lock_guard<std::mutex> lock(w.mu);
  for (auto it = w.guarded.begin(); it != w.guarded.end(); ++it)
    if (it->first == ctx_ && it->second == stop_) {
      w.guarded.erase(it);
      break;
    }
}

}  // namespace idprtl::internal
