#include "common/poll_service.h"

#include <pthread.h>

#include <algorithm>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

namespace idprtl::internal {
namespace {

// The thread starts with the first registration and sleeps while none is due. (Leaked on
// purpose: it may still wait at exit.) A forked child (multiprocessing) has no such thread,
// and the parent's waiting thread would block a notify of the copied condition variable for
// good (glibc), so the child gets a new mutex and condition variable (the old ones are
// leaked), drops the parent's registrations (the threads that made them are gone) and starts
// a thread with its first registration.
struct Service {
  struct Entry {
    PollService::Clock::time_point due;
    PollService::Callback callback;
  };
  std::mutex* mu = new std::mutex;
  std::condition_variable* cv = new std::condition_variable;
  std::map<std::uint64_t, Entry> entries;
  std::uint64_t next_id = 1;
  bool running = false;

  void Loop() {
    std::mutex* m = mu;  // (a forked child's thread gets the new ones)
    std::condition_variable* c = cv;
    std::unique_lock<std::mutex> lock(*m);
    for (;;) {
      if (entries.empty()) {
        c->wait(lock);
        continue;
      }
      const PollService::Clock::time_point now = PollService::Clock::now();
      PollService::Clock::time_point next = PollService::Clock::time_point::max();
      for (auto it = entries.begin(); it != entries.end();) {
        if (it->second.due <= now) {
          std::optional<PollService::Clock::time_point> again;
          try {
            again = it->second.callback(now);
          } catch (...) {
            again.reset();  // (a callback must not throw; one that does is done)
          }
          if (!again) {
            it = entries.erase(it);
            continue;
          }
          it->second.due = *again;
        }
        next = std::min(next, it->second.due);
        ++it;
      }
      if (next == PollService::Clock::time_point::max())
        c->wait(lock);
      else
        c->wait_until(lock, next);
    }
  }

  static Service& Get() {
    static Service* service = [] {
      auto* s = new Service;
      pthread_atfork([] { Get().mu->lock(); }, [] { Get().mu->unlock(); },
                     [] {
                       Service& c = Get();
                       c.mu = new std::mutex;
                       c.cv = new std::condition_variable;
                       c.running = false;
                       c.entries.clear();
                     });
      return s;
    }();
    return *service;
  }
};

}  // namespace

std::uint64_t PollService::Add(Clock::time_point due, Callback callback) {
  Service& s = Service::Get();
  std::lock_guard<std::mutex> lock(*s.mu);
  if (!s.running) {
    s.running = true;
    std::thread([&s] { s.Loop(); }).detach();
  }
  const std::uint64_t id = s.next_id++;
  s.entries.emplace(id, Service::Entry{due, std::move(callback)});
  s.cv->notify_one();
  return id;
}

void PollService::Remove(std::uint64_t id) {
  if (id == 0) return;
  Service& s = Service::Get();
  std::lock_guard<std::mutex> lock(*s.mu);
  s.entries.erase(id);
}

}  // namespace idprtl::internal
