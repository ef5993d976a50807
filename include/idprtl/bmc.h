#pragma once
// The discrete layer (paper section III-A, Algorithm 4's BMC): bounded model checking of the
// belief abstraction of design/abstraction.md with Z3, in (K,L)-loop form.
//
// DiscretePlanner proposes abstract paths (AbstractPath: destuttered cells, minimized
// required sets, loop) that satisfy the problem's formula, from the shortest bound upwards,
// and accepts counterexamples that exclude paths from every later answer. The encoding is
// the linear one of Latvala, Biere, Heljanko and Junttila (LMCS 2006), unrolled
// incrementally on one solver; see docs/discrete_layer.md for the details and the reasons.

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/problem.h"

namespace idprtl {

/// A path the search could not realize, to be excluded from later answers.
struct Counterexample {
  enum class Kind {
    /// Exclude exactly this lasso of cells (its `labels` and `loop`; `required` is ignored):
    /// every encoding of it, with any stuttering, any unrolling of the loop and any rotation
    /// of the loop start. Other lassos through the same cells stay allowed.
    kExactLasso,
    /// "Reaching cell `failed_cell` along these cells failed": exclude every path whose first
    /// failed_cell + 1 destuttered cells can be required to hold at least
    /// path.required[0..failed_cell], position by position after merging consecutive
    /// equal required sets (as synthesis merges them before the search): a later path is
    /// excluded when its first cells can be grouped into consecutive runs, every cell of
    /// run i requiring at least the i-th merged set, the last run starting at the failed
    /// cell. (So after "reaching a with nothing required before failed", a path through
    /// b to a is excluded too: it asks the search for more.) Blocking is on required sets:
    /// a later path is proposed only with required sets that do not contain the failed ones
    /// at some position <= failed_cell, so the search never receives a prefix at least as
    /// hard as one it failed on. `path` must be a path returned by Next() (destuttered).
    kPrefix,
  };
  Kind kind = Kind::kExactLasso;
  AbstractPath path;
  int failed_cell = -1;  // j, kPrefix only: 0 <= j < path.size()

  static Counterexample ExactLasso(AbstractPath p) { return {Kind::kExactLasso, std::move(p), -1}; }
  static Counterexample Prefix(AbstractPath p, int j) { return {Kind::kPrefix, std::move(p), j}; }
};

/// Proposes abstract paths of one Problem. Holds a Z3 solver (created on first need) and the
/// unrolling built so far; not copyable or movable, not thread safe. The Problem must outlive
/// the planner.
class DiscretePlanner {
 public:
  struct Options {
    /// Largest bound K tried: positions 0..K of the encoding, so a lasso of at most K cells
    /// or a finite path of at most K + 1 cells. Must be >= 0.
    int max_bound = 20;
    /// First bound tried by the first Next(). 0 <= initial_bound <= max_bound.
    int initial_bound = 2;
    /// After an unsatisfiable bound K the next one is max(K + 1, ceil(K * growth)), capped at
    /// max_bound. Stuttering makes the answer monotone in K, so geometric growth loses no
    /// path; growth = 1 tries every bound. Must be >= 1.
    double growth = 1.5;
    /// Wall-clock seconds one Next() may spend (Z3's timeout is set to what is left); <= 0
    /// means no limit. When it runs out, Next() returns kUnknown. The explicit first-path
    /// search (below) is not interrupted: its work is bounded by fixed limits instead (a few
    /// milliseconds), and a path it finds is returned even if that took longer than the budget.
    double time_budget_seconds = 60.0;
    /// Hand the search minimized required sets (design/abstraction.md); false leaves
    /// required = labels minus the constant `true`.
    bool minimize = true;
    /// After a path is found at bound K, look for a path at the smallest bound above the
    /// last unsatisfiable one (bisection, a few more checks): fewer cells for the search,
    /// at some cost in time. AbstractPath::bound is then that smallest bound.
    bool shortest = false;
    /// Answer the first Next() (before any Block()) with an explicit-state search of the
    /// abstraction instead of Z3 when the problem is small enough (docs/discrete_layer.md,
    /// "Explicit first path"): it returns a path of the smallest bound it can see, or gives up
    /// within fixed work limits and leaves the question to Z3. Z3 is set up only when it is
    /// needed, so a problem solved on its first path never creates a Z3 context. Never gives
    /// a verdict of its own: kExhausted always comes from Z3. false: Z3 from the first call.
    bool explicit_first_path = true;
    /// Raised from outside to stop (idprtl/interrupt.h): a Z3 check running then ends within
    /// milliseconds, and Next() returns kUnknown with the message "interrupted". Null: none.
    const std::atomic<bool>* stop = nullptr;

    /// True iff the options are usable; otherwise names the field and the rule in `error`.
    bool IsValid(std::string* error) const;
  };

  enum class Status {
    kPath,       // `path` satisfies the formula; found at bound `bound`
    kExhausted,  // no (further) path up to bound `bound` (= max_bound): a sound verdict
    kUnknown,    // Z3 gave up, the time budget ran out or the stop flag was raised; see `message`
  };

  struct Statistics {
    int bound = 0;                  // the bound of the last check of this call
    int checks = 0;                 // Z3 check() calls made by this call
    double z3_seconds = 0.0;        // seconds spent inside Z3 (encoding and checks) by this call
    double encoding_seconds = 0.0;  // the part of z3_seconds spent building the unrolling
    double explicit_seconds = 0.0;  // seconds spent in the explicit first-path search
    double total_seconds = 0.0;     // wall clock of this call
  };

  struct Result {
    Status status = Status::kUnknown;
    std::optional<AbstractPath> path;  // kPath only
    int bound = 0;  // kPath: bound of the path; kExhausted: bound proved path-free
    /// kExhausted only: true when the constraints independent of the bound are already
    /// unsatisfiable, which proves that the abstraction has no path at any bound (given the
    /// hard blocks).
    bool no_path_at_any_bound = false;
    /// kExhausted only: the soft blocks in force take part in the exhaustion (releasing one
    /// may give a path). With soft_blocks_at_any_bound, they (with the hard blocks) exclude
    /// every path at every bound, so that raising the bound cannot help before a release.
    bool soft_blocks_involved = false;
    bool soft_blocks_at_any_bound = false;
    std::string message;  // kUnknown: the reason (e.g. "z3: timeout"); otherwise a summary
    Statistics statistics;

    bool has_path() const { return status == Status::kPath; }
  };

  /// Throws std::invalid_argument if the options are invalid (message from IsValid).
  DiscretePlanner(const Problem& problem, const Options& options);
  explicit DiscretePlanner(const Problem& problem);
  ~DiscretePlanner();
  DiscretePlanner(const DiscretePlanner&) = delete;
  DiscretePlanner& operator=(const DiscretePlanner&) = delete;

  /// The next path not excluded by the blocks so far, at the smallest bound >= the current
  /// one (bounds only grow). Without a Block() in between, the same path may come again.
  Result Next();

  /// Excludes paths from every later answer, at every bound (blocks persist). Throws
  /// std::invalid_argument for a malformed counterexample (cells that are not sets of state
  /// subformulas, a failed_cell out of range, a loop start out of range).
  void Block(const Counterexample& counterexample);

  /// A soft block (the anytime search, docs/anytime_search.md): excludes what Block() would,
  /// until Release(handle). For counterexamples that are no proof (a failed Sparse-RRT
  /// search), which must get more effort later. Returns the block's handle. Throws as Block().
  int BlockSoft(const Counterexample& counterexample);
  /// Lifts the soft block `handle`: later answers may again be paths it excluded. A handle
  /// that is unknown or already released is ignored.
  void Release(int handle);
  /// Soft blocks in force.
  int soft_blocks() const;

  /// Raises Options::max_bound (never lowers it): after kExhausted at the old bound, the
  /// following Next() calls look further, up to `bound`.
  void RaiseMaxBound(int bound);
  int max_bound() const;

  /// Sets Options::time_budget_seconds for the following Next() calls (<= 0: no limit).
  void set_time_budget(double seconds);

  /// The label of the initial belief (with its covariance): cell 0 of every path.
  const std::vector<int>& initial_label() const;
  /// The state subformulas (the formula nodes that cells are made of).
  const std::vector<int>& state_subformulas() const;
  /// Sum of Statistics over every call so far.
  const Statistics& cumulative_statistics() const;

 private:
  friend Result ExplicitFirstPath(const Problem& problem, const Options& options);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The explicit first-path search alone, never Z3: what the first Next() of a fresh planner
/// with these options answers when that search finds a path (kPath, the same path), or
/// kUnknown with the reason the search gave up (docs/discrete_layer.md, "Explicit first
/// path"). Its work is counted, not timed; options.time_budget_seconds is not used. For a
/// caller that wants a cheap first proposal before deciding how deep Z3 must look.
DiscretePlanner::Result ExplicitFirstPath(const Problem& problem, const DiscretePlanner::Options& options);

/// Minimal required sets for a lasso of cells (design/abstraction.md): starting from
/// `start[k]`, greedily drops every state subformula whose removal keeps the formula true on
/// the lasso of sets, checked with the LTL evaluator (ltl.h). The constant `true` is never
/// listed. Requires the formula to hold on `start`.
std::vector<std::vector<int>> MinimizeRequired(const Formula& formula,
                                               const std::vector<std::vector<int>>& start,
                                               std::optional<int> loop);

/// What `idprtl check SPEC --paths N` shows: the first N paths, each blocked as an exact
/// lasso after it is found, and how the listing ended.
struct PathListing {
  std::vector<AbstractPath> paths;
  /// The result of the call that ended the listing early (kExhausted or kUnknown), if any.
  std::optional<DiscretePlanner::Result> end;
};
PathListing FirstPaths(const Problem& problem, int count, const DiscretePlanner::Options& options);

/// The text `idprtl check --paths N` prints for a listing, one block per path:
///   path 1: bound 4, 3 cells, loop from cell 2
///     cell 0: label {!line, home}; required {!line}
///     ...
/// then, if the listing ended early, "no further path up to bound K" or
/// "unknown after N paths: REASON".
std::string FormatPaths(const Problem& problem, const PathListing& listing);

}  // namespace idprtl
