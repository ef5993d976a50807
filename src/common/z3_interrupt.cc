#include "common/z3_interrupt.h"

#include <pthread.h>

#include <chrono>
#include <condition_variable>
#include <list>
#include <mutex>
#include <thread>
#include <utility>

namespace idprtl::internal {
namespace {

// The watcher: one thread for the process, started with the first guard that has a flag,
// that sleeps while no guard is registered. Z3_interrupt is called with the registry's mutex
// held, and a guard unregisters under it before its context goes, so a context is never
// interrupted after its guard is gone. (Leaked on purpose: the thread may still wait at exit.)
// A forked child (multiprocessing) has no watcher thread, and the parent's waiting thread
// would block a notify of the copied condition variable for good (glibc), so the child gets
// a new mutex and condition variable (the old ones are leaked) and its first guard starts a
// thread.
struct Watcher {
  std::mutex* mu = new std::mutex;
  std::condition_variable* cv = new std::condition_variable;
  std::list<std::pair<Z3_context, const std::atomic<bool>*>> guarded;
  bool running = false;

  void Loop() {
    std::mutex* m = mu;  // (a forked child's thread gets the new ones)
    std::condition_variable* c = cv;
    std::unique_lock<std::mutex> lock(*m);
    for (;;) {
      if (guarded.empty()) {
        c->wait(lock);
        continue;
      }
      for (const auto& [ctx, stop] : guarded)
        if (stop->load(std::memory_order_relaxed)) Z3_interrupt(ctx);
      c->wait_for(lock, std::chrono::milliseconds(Z3InterruptGuard::kPollMilliseconds));
    }
  }

  // With mu held.
  void EnsureRunning() {
    if (running) return;
    running = true;
    std::thread([this] { Loop(); }).detach();
  }

  static Watcher& Get() {
    static Watcher* watcher = [] {
      auto* w = new Watcher;
      pthread_atfork([] { Get().mu->lock(); }, [] { Get().mu->unlock(); },
                     [] {
                       Watcher& c = Get();
                       c.mu = new std::mutex;
                       c.cv = new std::condition_variable;
                       c.running = false;
                       c.guarded.clear();  // the threads that registered them are gone
                     });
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
  std::lock_guard<std::mutex> lock(*w.mu);
  w.EnsureRunning();
  w.guarded.emplace_back(ctx_, stop_);
  w.cv->notify_one();
}

Z3InterruptGuard::~Z3InterruptGuard() {
  if (!stop_) return;
  Watcher& w = Watcher::Get();
  std::lock_guard<std::mutex> lock(*w.mu);
  for (auto it = w.guarded.begin(); it != w.guarded.end(); ++it)
    if (it->first == ctx_ && it->second == stop_) {
      w.guarded.erase(it);
      break;
    }
}

}  // namespace idprtl::internal
