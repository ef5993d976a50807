#include "synthesis/retry_schedule.h"

#include <algorithm>
#include <climits>

namespace idprtl::internal {

long long Luby(long long i) {
  // Luby, Sinclair and Zuckerman: t_i = 2^(k-1) if i = 2^k - 1, else t_{i - 2^(k-1) + 1}
  // for 2^(k-1) <= i < 2^k - 1.
  while (true) {
    long long k = 1;
    while ((1LL << k) - 1 < i) ++k;
    if ((1LL << k) - 1 == i) return 1LL << (k - 1);
    i -= (1LL << (k - 1)) - 1;
  }
}

namespace {
int RoundSearches(int first, int round) {
  const long long n = static_cast<long long>(std::max(1, first)) << std::min(round, 20);
  return static_cast<int>(std::min<long long>(n, INT_MAX / 2));
}
}  // namespace

RetrySchedule::Search RetrySchedule::Next(const std::string& key) {
  Path& p = paths_[key];
  Search s;
  if (!p.started) {
    p.started = true;
    p.round_left = RoundSearches(settings_.first_round_searches, 0);
    p.run = 1;
    p.run_left = settings_.restart_unit > 0 ? Luby(1) * settings_.restart_unit : LLONG_MAX;
  } else if (p.run_left <= 0) {
    ++p.run;
    p.run_left = Luby(p.run) * settings_.restart_unit;
    s.restart = true;
    ++restarts_;
  }
  s.round = p.round;
  return s;
}

bool RetrySchedule::Failed(const std::string& key) {
  Path& p = paths_[key];
  ++p.failures;
  --p.round_left;
  if (p.run_left != LLONG_MAX) --p.run_left;
  return p.round_left <= 0;
}

int RetrySchedule::failures(const std::string& key) const {
  const auto it = paths_.find(key);
  return it == paths_.end() ? 0 : it->second.failures;
}

void RetrySchedule::AddSoftBlock(const std::string& key, int handle) {
  auto [it, inserted] = blocked_.try_emplace(key, order_, std::vector<int>{});
  if (inserted) ++order_;
  it->second.second.push_back(handle);
}

std::optional<RetrySchedule::Release> RetrySchedule::ReleaseLeastTried() {
  auto best = blocked_.end();
  for (auto it = blocked_.begin(); it != blocked_.end(); ++it) {
    if (best == blocked_.end()) {
      best = it;
      continue;
    }
    const int a = failures(it->first), b = failures(best->first);
    if (a < b || (a == b && it->second.first < best->second.first)) best = it;
  }
  if (best == blocked_.end()) return std::nullopt;
  Release r;
  r.key = best->first;
  r.handles = std::move(best->second.second);
  blocked_.erase(best);
  Path& p = paths_[r.key];
  ++p.round;
  p.round_left = RoundSearches(settings_.first_round_searches, p.round);
  r.round = p.round;
  ++retried_;
  return r;
}

int RetrySchedule::least_round() const {
  int least = INT_MAX;
  for (const auto& [key, entry] : blocked_) least = std::min(least, paths_.at(key).round);
  return least == INT_MAX ? 0 : least;
}

}  // namespace idprtl::internal
