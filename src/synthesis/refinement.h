#pragma once
// Internal to src/synthesis: refinement (CEGAR) driven by search failures (issue 13 item 3;
// docs/discrete_layer.md, "Refinement driven by search failures").
//
// When the continuous layer has failed on a merged abstract path as often as it may (the
// synthesizer calls this just before the path is blocked), and the path's cells up to the failure
// require non-convex state subformulas (a disjunction, a negated box), those subformulas are
// split into their convex DNF terms in the product of the emptiness check (FindRefinedWitness
// with EmptinessOptions::split_only); every other subformula keeps its coarse label. The
// refined run's cells are convex where it matters; they are handed to the continuous layer
// (the convex stage first, where the options allow it, then the Sparse-RRT) as a path over a
// copy of the problem whose formula holds the pieces as And nodes. A refined product without
// an accepting run is a proof. Each set of split subformulas is asked at most once (the sets
// only grow, by union, so at most one attempt per disjunctive subformula plus one): a failed
// refined search is remembered and never repeated, and the loop terminates.

#include <atomic>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "idprtl/abstract_path.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/search.h"
#include "idprtl/trajopt.h"
#include "idprtl/verify.h"

namespace idprtl::internal {

/// The state subformulas in required[0..last] of `path` whose DNF has two or more terms (at
/// most 64; beyond that none is split), sorted.
std::vector<int> NonConvexRequired(const Formula& formula, const AbstractPath& path, int last);

class FailureRefinement {
 public:
  struct Settings {
    bool convex_stage = true;  // try the convex stage on the refined path first
    ConvexStage::Disjunctions disjunctions = ConvexStage::Disjunctions::kAuto;
    ConvexStage::MilpSolver milp_solver = ConvexStage::MilpSolver::kCbc;
    bool sparse_rrt = true;    // then the Sparse-RRT
    /// The Sparse-RRT's options as the synthesizer sets them (samples, noise
    /// margin); the refinement sets its convex steering, seed and time budget.
    FeasibilitySearch::Options search;
    std::uint64_t seed = 0;
    double time_budget = 10.0;           // wall seconds for the whole attempt
    double emptiness_cpu_seconds = 1.0;  // CPU budget of the refined product
  };

  struct Outcome {
    enum class Kind {
      kNotTried,  // nothing non-convex to split, or this split set was asked before
      kProof,     // the refined product has no accepting run: `proof`, `proof_detail`
      kSolved,    // `plan` (valid under VerifyPlan of the original problem), `coarse`, `stage`
      kFailed,    // the refined product gave up, or the continuous layer failed on its run
      kTimeout,   // the time budget ran out (or the stop flag was raised)
    };
    Kind kind = Kind::kNotTried;
    std::string message;
    std::string proof, proof_detail;
    std::optional<Plan> plan;
    std::optional<VerifyResult> verification;
    /// kSolved: the refined run's coarse image (required sets of the original formula),
    /// cell by cell aligned with the refined path the plan's `cells` index.
    std::optional<AbstractPath> coarse;
    /// The refined path handed to the continuous layer (nodes of a copy of the formula with
    /// the pieces added), whenever the refined product had a run.
    std::optional<AbstractPath> refined;
    std::string stage;        // "convex" or "sparse_rrt"
    std::vector<int> split;   // the subformulas split (kNotTried: empty)
    int refined_cells = 0;    // cells of the refined (merged) path
    double emptiness_seconds = 0.0, convex_seconds = 0.0, search_seconds = 0.0;
    int convex_plans = 0;
    long long convex_lp_solves = 0;
    long long convex_milp_solves = 0;
    long long tree_nodes = 0;
  };

  explicit FailureRefinement(const Problem& problem) : problem_(problem) {}

  /// `path`: the merged path that failed; `failed_cell`: the first merged cell not reached
  /// (path.size() or more: every cell was reached, the loop failed).
  Outcome Try(const AbstractPath& path, int failed_cell, const Settings& settings,
              const std::atomic<bool>* stop = nullptr);

 private:
  const Problem& problem_;
  std::vector<int> split_;               // union of every split set asked so far
  std::set<std::vector<int>> asked_;
};

}  // namespace idprtl::internal
