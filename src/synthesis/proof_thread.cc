#include "synthesis/proof_thread.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "common/poll_service.h"

#include "idprtl/interrupt.h"

namespace idprtl::internal {

ProofThread::ProofThread(const Problem& problem, EmptinessOptions options, std::atomic<bool>* proved,
                         std::chrono::milliseconds delay)
    : problem_(problem), options_(std::move(options)), proved_(proved), start_(std::chrono::steady_clock::now()) {
  options_.stop = &end_;
  if (delay.count() <= 0) {
    Launch();
    return;
  }
  // The delayed start is the poll service's (common/poll_service.h): a quick solve starts and
  // joins no thread at all.
  poll_ = PollService::Add(start_ + delay, [this](PollService::Clock::time_point) {
    Launch();
    return std::optional<PollService::Clock::time_point>();
  });
}

ProofThread::~ProofThread() {
  PollService::Remove(poll_);  // (then a start that has not happened never will)
  end_ = true;
  if (thread_.joinable()) thread_.join();
}

void ProofThread::Launch() {
  if (options_.time_budget_seconds > 0)  // the budget counts from the start
    options_.time_budget_seconds = std::max(
        0.05, options_.time_budget_seconds -
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  try {
    thread_ = std::thread([this] { Run(); });
  } catch (...) {
    // No thread (the system's limit): Wait() rethrows this, as an error of the check.
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    seconds_ = 0.0;
    done_ = true;
  }
}

void ProofThread::Run() {
  std::optional<EmptinessResult> result;
  std::exception_ptr error;
  try {
    if (end_) throw Interrupted();
    result = CheckEmptiness(problem_, options_);
  } catch (const Interrupted&) {
    // Stopped by the destructor or the solve's end: no result.
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = std::move(result);
    error_ = error;
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    done_ = true;
  }
  if (proved_ && result_ && result_->status == EmptinessResult::Status::kEmpty) *proved_ = true;
  finished_.notify_all();
}

std::optional<EmptinessResult> ProofThread::Wait(const std::atomic<bool>* stop) {
  if (poll_) {
    // No more delay: start now unless the service has started it.
    PollService::Remove(poll_);
    poll_ = 0;
    if (!thread_.joinable()) Launch();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_) {
    if (stop && stop->load()) return std::nullopt;
    finished_.wait_for(lock, std::chrono::milliseconds(5));
  }
  if (error_) std::rethrow_exception(error_);
  return result_;
}

double ProofThread::seconds() const {
  const double s = seconds_.load();
  if (s >= 0) return s;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

int AutomaticThreads() {
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::clamp(hw == 0 ? 1u : hw, 1u, 4u));
}

}  // namespace idprtl::internal
