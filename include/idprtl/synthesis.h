#pragma once
// idPRTL end to end (paper Algorithm 4): the counterexample-guided loop between the discrete
// layer (DiscretePlanner, bmc.h), which proposes abstract paths, and the feasibility search
// (FeasibilitySearch, search.h), which realizes them or reports how far it got.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "idprtl/abstract_path.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/trajopt.h"

namespace idprtl {

namespace internal {
class ProofThread;
struct Decomposition;
}

class Synthesizer {
 public:
  /// The bound BMC tries first when Options::max_bound is automatic.
  static constexpr int kDefaultBound = 20;
  struct Options {
    /// Seed of the search; iteration i searches with seed + i. Same seed, same result.
    std::uint64_t seed = 0;
    /// Wall-clock seconds for the whole solve, every phase included.
    double time_limit = 60.0;
    /// Largest discrete path bound K tried. 0 (the default): automatic, i.e. kDefaultBound
    /// unless the abstraction needs more (the emptiness check's witness, emptiness.h). With a
    /// user's bound a path-free bound is a bounded result: `unknown`, never `infeasible`.
    int max_bound = 0;
    /// Searches (iterations) the solve may run; 0 (the default): no limit. At the limit the
    /// solve ends `unknown` ("iteration limit of N reached"): a budget that does not depend on
    /// the clock or the load (the same seed runs the same searches).
    int max_iterations = 0;
    /// N: feasibility-search samples per cell of each abstract path.
    int samples = 2000;
    /// Sparse-RRT searches of one merged abstract path in its first round (new seeds) before
    /// the path's counterexample goes back to BMC as a soft block. The anytime schedule
    /// (docs/anytime_search.md) retries soft blocks when BMC runs out of paths, each round
    /// twice as long as the path's round before.
    int search_attempts = 2;
    /// Restarts against heavy-tailed search times: a path's searches form runs of Luby
    /// lengths, run i continuing one tree for luby(i) * restart_unit searches; then the tree
    /// is dropped and a new one grown (with a new seed). 0: one tree for ever (no restarts).
    int restart_unit = 4;
    /// FeasibilitySearch::Options::information_share: the share of the Sparse-RRT's target
    /// means drawn towards informative states where the noise depends on the state.
    double information_share = 0.0;
    /// Time bounds: the Sparse-RRT prunes vertices that can no longer meet a deadline forced at
    /// position 0 (FeasibilitySearch::Options::deadlines, docs/time_bounds.md). Off: the tree
    /// grows as for the untimed formula (for measurements).
    bool deadline_pruning = true;
    /// The refinement driven by search failures (docs/discrete_layer.md) is asked when a round
    /// of a path ends after at least this many searches of it in all (or its loop is stuck):
    /// a failed search is often luck, and a later seed succeeds on the coarse cells (the
    /// closed-loop quadrotor: at its 11th search), where a refinement only costs.
    int refine_after_searches = 20;
    /// Portfolio (docs/feasibility_search.md): try the convex LP stage (trajopt.h) on each
    /// abstract path before the belief Sparse-RRT. With constant noise, a path whose LP without
    /// disjunctions is infeasible at cell j for every duration tried is blocked at cell j
    /// without running the Sparse-RRT; otherwise the Sparse-RRT is the fallback.
    bool convex_stage = true;
    /// Only the whole-horizon MILP (trajopt.h, SolveHorizon; CLI `--stage horizon_milp`): no
    /// abstraction, no search. A bounded formula is solved over its whole horizon (a plan
    /// without loop of FormulaHorizon steps, as stlpy's MICP), any other at the hover shapes of
    /// docs/time_bounds.md. Never `infeasible`: an infeasible MILP is `unknown` with the reason.
    bool horizon_milp_only = false;
    /// The convex stage's disjunctive cells (ConvexStage::Options::disjunctions, milp_solver;
    /// docs/feasibility_search.md, "Disjunctions as a MILP").
    ConvexStage::Disjunctions disjunctions = ConvexStage::Disjunctions::kAuto;
    ConvexStage::MilpSolver milp_solver = ConvexStage::MilpSolver::kCbc;
    /// FeasibilitySearch::Options::noise_margin and noise_margin_eps_factor (closed_loop,
    /// state-dependent noise only).
    bool noise_margin = true;
    double noise_margin_eps_factor = 2.0;
    /// With the margin, the searches of a merged abstract path run with the margin alone for
    /// their first `margin_only_attempts` attempts (and while less than half of `time_limit`
    /// is used); the later ones may fall back to the search without it
    /// (FeasibilitySearch::Options::noise_margin_fallback). False: never fall back.
    bool noise_margin_fallback = true;
    int margin_only_attempts = 10;
    /// Portfolio: before the convex stage, a short Sparse-RRT slice with this many samples per
    /// cell (0: none). On small problems the Sparse-RRT usually needs far fewer LP-solve-times
    /// than the convex stage (docs/feasibility_search.md measures both); its tree is kept, so
    /// the fallback search continues from it.
    int rrt_first_samples = 100;
    /// Problems with at most this many states run the Sparse-RRT first with all `samples`
    /// (the convex stage is then the fallback): on the 4-state peer problems it is 10-100
    /// times faster than the LPs (docs/feasibility_search.md).
    int rrt_first_max_states = 6;
    /// Threads of a solve (docs/anytime_search.md, "Threads"): with 2 or more the unbounded
    /// emptiness check (the proof) runs on its own thread beside BMC and the search, and the
    /// first conclusive answer wins; with 1 the check runs in turn, as a stage. 0: automatic,
    /// the hardware's count, at most 4. At most 256. The same seed and the same count give the
    /// same plan; a race can change only when a proof is found and which one is reported.
    int threads = 0;
    /// The statistical certificate (certificate.h, docs/closed_loop.md): under `chance:
    /// closed_loop` with state-dependent noise, every verified plan is flown
    /// `statistical_runs` times (seeded with `seed`) and each relied pair tested at confidence
    /// 1 - `statistical_beta`; a failing pair tightens its atom's eps and the search repeats,
    /// for at most `statistical_rounds` plans, then `unknown`. Never runs for constant noise
    /// or `mlo`. `statistical_check = false` turns it off.
    bool statistical_check = true;
    int statistical_runs = 2000;      // 100..10^6
    double statistical_beta = 1e-3;   // (0, 0.5)
    int statistical_rounds = 4;       // >= 1
    /// Decomposition of independent robots (synthesis/decomposition.h, docs/feasibility_search.md,
    /// "Decomposition"): when the problem is block-diagonal over groups of states and the formula
    /// a conjunction over them, plan each group alone, combine the plans in time and verify the
    /// whole; otherwise, or when that fails, the joint solve in the time left.
    bool decompose = true;
    /// Raised from outside (e.g. by SIGINT) to stop the solve; polled often.
    const std::atomic<bool>* stop = nullptr;

    /// The options of a spec: its `solver:` section over these defaults.
    static Options FromProblem(const Problem& problem);
    /// True iff usable; otherwise names the field and the rule in `error`.
    bool IsValid(std::string* error) const;
  };

  enum class Status { kFeasible, kInfeasible, kUnknown };

  struct Statistics {
    int bound = 0;           // bound of the last abstract path (or of the exhausted check)
    int iterations = 0;      // abstract paths tried by the search
    int blocked = 0;         // counterexamples handed back to the discrete layer
    long long tree_nodes = 0;
    double bmc_seconds = 0.0;
    /// The unbounded emptiness check (emptiness.h) on the solve's thread, or waiting for the
    /// proof thread's answer.
    double emptiness_seconds = 0.0;
    /// The proof thread's run (threads >= 2), beside the rest: not part of total_seconds' sum.
    double proof_thread_seconds = 0.0;
    double search_seconds = 0.0;    // Sparse-RRT
    double convex_seconds = 0.0;    // convex stage
    int convex_plans = 0;           // abstract paths the convex stage tried
    long long convex_lp_solves = 0; // LPs it solved
    long long convex_milp_solves = 0;  // MIPs it solved (the MILP path for disjunctions)
    /// Time bounds: plan shapes the whole-horizon MILP tried (trajopt.h, SolveHorizon; plan
    /// stats key `horizon_milps`, written when nonzero).
    int horizon_milps = 0;
    /// "milp" if a convex solve of this synthesis solved a MIP, "lp" if the convex stage ran
    /// LPs only, empty if it never ran (plan stats key `convex_program`).
    std::string convex_program;
    int convex_blocked = 0;         // counterexamples named by the convex stage
    /// Refinements driven by search failures (docs/discrete_layer.md): refined products asked
    /// after the continuous layer failed on a path with non-convex required cells.
    int refinements = 0;
    /// The anytime schedule (docs/anytime_search.md): Sparse-RRT restarts (a fresh tree on a
    /// path searched before), and soft blocks released for another round of searches.
    int restarts = 0;
    int retried_paths = 0;
    /// The statistical certificate's flights (docs/closed_loop.md, "Statistical certificate"):
    /// every round's check of a verified plan (plan stats key `certificate_seconds`, written
    /// when positive).
    double certificate_seconds = 0.0;
    double total_seconds = 0.0;
    /// total_seconds minus the stage times above (bmc, emptiness, search, convex, certificate): setting up
    /// (the steering's Riccati solutions, the search's tables), progress reports, and the
    /// plan's estimate covariances.
    double other_seconds = 0.0;
    /// The stage that produced the plan: "convex" or "sparse_rrt" (empty without a plan); a
    /// plan combined from groups names its groups' stages ("convex+sparse_rrt" if both).
    std::string stage;
    /// Groups of the decomposition when it ran (0: it did not apply); the plan or proof is the
    /// decomposition's iff `decomposed`.
    int decomposition_groups = 0;
    bool decomposed = false;

    /// The stage times that other_seconds completes to total_seconds: bmc, emptiness, search,
    /// convex and certificate seconds.
    double StageSeconds() const {
      return bmc_seconds + emptiness_seconds + search_seconds + convex_seconds + certificate_seconds;
    }

    /// Calls visit(name, value) for every field above, in order: the one list of the fields
    /// for reports and bindings (the Python `Result.statistics` dict is built from it). A new
    /// field is added here too.
    template <class Visitor>
    void Visit(Visitor&& visit) const {
      visit("bound", bound);
      visit("iterations", iterations);
      visit("blocked", blocked);
      visit("tree_nodes", tree_nodes);
      visit("bmc_seconds", bmc_seconds);
      visit("emptiness_seconds", emptiness_seconds);
      visit("proof_thread_seconds", proof_thread_seconds);
      visit("search_seconds", search_seconds);
      visit("convex_seconds", convex_seconds);
      visit("convex_plans", convex_plans);
      visit("convex_lp_solves", convex_lp_solves);
      visit("convex_milp_solves", convex_milp_solves);
      visit("horizon_milps", horizon_milps);
      visit("convex_program", convex_program);
      visit("convex_blocked", convex_blocked);
      visit("refinements", refinements);
      visit("restarts", restarts);
      visit("retried_paths", retried_paths);
      visit("certificate_seconds", certificate_seconds);
      visit("total_seconds", total_seconds);
      visit("other_seconds", other_seconds);
      visit("stage", stage);
      visit("decomposition_groups", decomposition_groups);
      visit("decomposed", decomposed);
    }
  };

  /// One line per iteration, for progress reports.
  struct Iteration {
    int index = 0;
    int bound = 0;
    std::string path;  // the cells, readable
    int cells = 0;
    int deepest_cell = -1;
    long long vertices = 0;
    bool success = false;
    std::string outcome;  // "feasible", "prefix blocked at cell 3", ...
    double elapsed = 0.0;
  };

  struct Result {
    Status status = Status::kUnknown;
    std::string message;                // the reason for infeasible / unknown; a summary otherwise
    /// kInfeasible only (always set then): a short tag of the argument that excludes every
    /// plan of every length, e.g. "abstraction-empty" or "covariance-lower-bound"
    /// (plan-format.md 1.1, `proof`), and free text naming what no plan can reach.
    std::string proof;
    std::string proof_detail;
    std::optional<Plan> plan;           // iff feasible: verified
    std::optional<AbstractPath> path;   // the abstract path of the plan
    Statistics statistics;
    /// The statistical certificate of the plan, when the check ran and passed (certificate.h);
    /// written to the plan file as `statistical_certificate`.
    std::optional<StatisticalCertificateRecord> certificate;

    bool success() const { return status == Status::kFeasible; }
    /// status, plan length, loop, time, iterations on one line.
    std::string BriefReport() const;
    /// The plan file of the contract for this result.
    PlanFile ToPlanFile(const Problem& problem) const;
  };

  /// Throws std::invalid_argument for invalid options.
  Synthesizer(const Problem& problem, const Options& options);
  ~Synthesizer();
  Synthesizer(const Synthesizer&) = delete;
  Synthesizer& operator=(const Synthesizer&) = delete;

  /// Called after every iteration (for progress lines); may be empty.
  void set_progress(std::function<void(const Iteration&)> progress) { progress_ = std::move(progress); }

  /// Never throws Interrupted: a raised Options::stop ends the solve `unknown` with the
  /// message "interrupted" (also in the middle of a Z3 check or an LP).
  Result Solve();

 private:
  Result SolveRound();  // one CEGIS solve of problem_ (Solve without the statistical check)
  Result SolveInto(Result* result);  // SolveRound's body; `result` keeps the statistics when interrupted
  bool ProveDeadlineMissed(Result* result);  // timed formulas: deadline_proof.h, before SolveInto
  /// Coupled robots with threads >= 2 (synthesis/solve_race.cc): the decomposition and the
  /// joint solve at once, the first decisive answer reported; `note` the decomposition's reason
  /// when it had none.
  Result SolveRace(const internal::Decomposition& d, std::string* note);

  // Time bounds (spec v1.2): the layers work on `problem_`, the untimed formula the timed
  // one implies (UntimedProblem); a plan is accepted only if VerifyPlan on `given_`, the
  // exact timed problem, accepts it. Without time bounds both are the problem as given.
  const Problem& given_;
  std::unique_ptr<Problem> untimed_;
  const Problem& problem_;
  Options options_;
  int threads_ = 1;  // options_.threads resolved
  /// The joint solve of a race (SolveRace): no emptiness run before the first proposal (a
  /// team's product does not finish within its budget; the later runs are unchanged).
  bool skip_upfront_emptiness_ = false;
  /// During Solve (threads >= 2): the proof thread, once started, and its flag (raised on a
  /// proof; the solve's stop flag watches it).
  std::unique_ptr<internal::ProofThread> proof_thread_;
  std::atomic<bool> proof_raised_{false};
  /// During Solve: why the stop flag is up (interrupted, or the time limit).
  std::function<std::string()> stop_reason_;
  std::function<void(const Iteration&)> progress_;
};

const char* ToString(Synthesizer::Status status);

}  // namespace idprtl
