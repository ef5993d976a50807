#pragma once
// The anytime search's schedule (docs/anytime_search.md): how much Sparse-RRT effort each
// abstract path gets, when its tree restarts, and which search-failure counterexample goes
// back to the discrete layer softly and is retried first.
//
// A failed Sparse-RRT search is evidence, not a proof. So a path's counterexample is a soft
// block (DiscretePlanner::BlockSoft) that carries the effort the path has had, and when the
// discrete layer runs out of paths the least-tried soft block is released for another round,
// twice as long as the one before. That is the completeness argument: every soft-blocked path
// gets unbounded total effort as time grows (the least-tried one is always next, and each of
// its rounds doubles its total), so the probabilistic completeness of the Sparse-RRT on each
// path carries over to the loop.
//
// Within a path's rounds the searches form restart runs of Luby lengths (Luby, Sinclair and
// Zuckerman 1993): run i continues one tree for luby(i) units of `restart_unit` searches, then
// the tree is dropped and the next run starts afresh with a new seed. Against heavy-tailed run
// times (Gomes, Selman and Kautz 1998) this is within a log factor of the best fixed cut-off.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace idprtl::internal {

/// The Luby sequence 1, 1, 2, 1, 1, 2, 4, 1, 1, 2, ...; i >= 1.
long long Luby(long long i);

class RetrySchedule {
 public:
  struct Settings {
    /// Searches of a path in its first round (Synthesizer::Options::search_attempts); round r
    /// gives first_round_searches * 2^r more (r capped at 20).
    int first_round_searches = 20;
    /// Searches per Luby unit: run i of a path continues one tree for luby(i) * restart_unit
    /// searches. 0: never restart (one tree for ever).
    int restart_unit = 4;
  };

  /// What the next search of a path is.
  struct Search {
    bool restart = false;  // drop the path's tree and start afresh
    int round = 0;         // the path's round (0: its first)
  };

  explicit RetrySchedule(const Settings& settings) : settings_(settings) {}

  /// The next search of the merged path `key` (called before it runs).
  Search Next(const std::string& key);
  /// Records a failed search of `key`; true when its round's searches are used up.
  bool Failed(const std::string& key);
  /// Failed searches of `key` so far, over all rounds.
  int failures(const std::string& key) const;

  /// A soft block of `key` went to the discrete layer under `handle`.
  void AddSoftBlock(const std::string& key, int handle);
  /// Soft-blocked keys not released.
  bool has_soft_blocks() const { return !blocked_.empty(); }
  /// Whether `key` is soft-blocked now (not in a retry round).
  bool soft_blocked(const std::string& key) const { return blocked_.count(key) > 0; }
  /// The least-tried soft-blocked key (fewest searches so far; ties: blocked first), its
  /// round advanced; the caller releases the returned handles. nullopt without soft blocks.
  struct Release {
    std::string key;
    std::vector<int> handles;
    int round = 0;
  };
  std::optional<Release> ReleaseLeastTried();
  /// The smallest round among the soft-blocked keys (0 without any).
  int least_round() const;

  int restarts() const { return restarts_; }
  int retried() const { return retried_; }

 private:
  struct Path {
    int failures = 0;      // failed searches, all rounds
    int round = 0;
    int round_left = 0;    // searches left in this round
    long long run = 0;     // Luby run index (1-based once started)
    long long run_left = 0;  // searches left in this run
    bool started = false;
  };
  Settings settings_;
  std::map<std::string, Path> paths_;
  std::map<std::string, std::pair<long long, std::vector<int>>> blocked_;  // key -> (order, handles)
  long long order_ = 0;
  int restarts_ = 0;
  int retried_ = 0;
};

}  // namespace idprtl::internal
