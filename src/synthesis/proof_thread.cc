#include "synthesis/proof_thread.h"

#include <algorithm>
#include <chrono>

#include "idprtl/interrupt.h"

namespace idprtl::internal {

ProofThread::ProofThread(const Problem& problem, EmptinessOptions options, std::atomic<bool>* proved,
                         std::chrono::milliseconds delay)
    : delay_(delay), proved_(proved), start_(std::chrono::steady_clock::now()) {
  options.stop = &end_;
  thread_ = std::thread([this, &problem, options] { Run(problem, options); });
}

ProofThread::~ProofThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);  // (so that the delay's wait sees it)
    end_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void ProofThread::Run(const Problem& problem, EmptinessOptions options) {
  std::optional<EmptinessResult> result;
  std::exception_ptr error;
  if (delay_.count() > 0) {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, delay_, [this] { return end_.load() || hurry_; });
    if (!end_ && options.time_budget_seconds > 0)  // the budget counts from the start
      options.time_budget_seconds = std::max(
          0.05, options.time_budget_seconds -
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  try {
    if (end_) throw Interrupted();
    result = CheckEmptiness(problem, options);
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
  std::unique_lock<std::mutex> lock(mutex_);
  hurry_ = true;
  wake_.notify_all();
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
