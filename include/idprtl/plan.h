#pragma once
// Plans and plan files (../shared/contracts/plan-format.md, idprtl-plan/1).

#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl {

/// A plan: inputs u[0..H-1], an optional loop start l (the run repeats l..H-1), and the MLO
/// beliefs b[0..H] with their cell indices (filled by planners and readers; the verifier
/// recomputes the beliefs from the inputs).
struct Plan {
  std::vector<Eigen::VectorXd> inputs;
  std::optional<int> loop_start;
  std::vector<Belief> beliefs;  // H + 1 when known, else empty
  std::vector<int> cells;       // H + 1 indices into the discrete path's cells, or empty
  /// Plan format 1.1, required with `execution.chance: closed_loop`: F (m x n) and
  /// D[0..H] (ChanceModel::EstimateCovariances, control.h); empty when not known.
  std::optional<Eigen::MatrixXd> feedback_gain;
  std::vector<Eigen::MatrixXd> estimates;
  /// idprtl extension (`expected_covariances`, `expected_estimate_covariances`), required with
  /// `execution.noise: expected` and state-dependent noise: S~[0..H] and D~[0..H] of
  /// ComputeExpectedNoiseCovariances (control.h), the covariances the chances are certified on
  /// (S~ + D~ for the atoms, D~ for the back-offs); empty otherwise.
  std::vector<Eigen::MatrixXd> expected_covariances, expected_estimates;
  int steps() const { return static_cast<int>(inputs.size()); }
};

/// Beliefs of a plan from the problem's initial belief (H + 1 entries).
std::vector<Belief> SimulatePlan(const Problem& problem, const std::vector<Eigen::VectorXd>& inputs);

class BeliefDynamics;
/// The same steps with a caller's BeliefDynamics, whose covariance cache may already hold them;
/// bit-identical to the above for the same system and initial belief.
std::vector<Belief> SimulatePlan(const BeliefDynamics& dynamics, const Belief& initial,
                                 const std::vector<Eigen::VectorXd>& inputs);

enum class PlanStatus { kFeasible, kInfeasible, kUnknown };
const char* ToString(PlanStatus status);

struct PlanStats {
  int bound = 0;
  int iterations = 0;
  long long tree_nodes = 0;
  double bmc_seconds = 0.0;
  double search_seconds = 0.0;
  double total_seconds = 0.0;
  /// Which stage produced the plan: "convex" (the LP stage, trajopt.h), "sparse_rrt", or
  /// "horizon_milp" (time bounds: the whole-horizon MILP, trajopt.h SolveHorizon); empty
  /// without a plan. Written as the optional key `stage`.
  std::string stage;
  /// "lp" or "milp": whether the convex stage solved only LPs or also a MIP for disjunctive
  /// cells (optional key `convex_program`, written when the convex stage ran; idprtl extension).
  std::string convex_program;
  /// Time bounds: plan shapes the whole-horizon MILP tried (optional key `horizon_milps`,
  /// written when positive; idprtl extension).
  int horizon_milps = 0;
  /// Seconds in the convex stage (optional key `convex_seconds`, written when positive).
  double convex_seconds = 0.0;
  /// Refinements driven by search failures (optional key `refinements`, written when positive).
  int refinements = 0;
  /// Seconds in the unbounded emptiness check (optional key `emptiness_seconds`, written when
  /// positive; idprtl extension).
  double emptiness_seconds = 0.0;
  /// The anytime schedule (docs/anytime_search.md): Sparse-RRT restarts and soft blocks
  /// retried (optional keys `restarts` and `retried_paths`, written when positive; idprtl
  /// extension).
  int restarts = 0;
  int retried_paths = 0;
  /// Seconds the proof thread ran beside the rest (threads >= 2; optional key
  /// `proof_thread_seconds`, written when positive; not part of total_seconds' sum).
  double proof_thread_seconds = 0.0;
  /// Seconds in the statistical certificate's flights, every round (optional key
  /// `certificate_seconds`, written when positive; idprtl extension).
  double certificate_seconds = 0.0;
  /// total_seconds minus bmc, emptiness, search, convex and certificate seconds (optional key
  /// `other_seconds`, written when positive): set-up, reports, the plan's estimates.
  double other_seconds = 0.0;
  /// Decomposition of independent robots (docs/feasibility_search.md, "Decomposition"): the
  /// number of groups when it ran (optional key `decomposition_groups`, written when positive),
  /// and whether the plan or proof is its own (optional key `decomposed`, written when
  /// decomposition_groups is; false: the joint solve's after a fallback). idprtl extension.
  int decomposition_groups = 0;
  bool decomposed = false;
};

/// Runs of a flown whole task: successes of trials, with the 95% Wilson interval.
struct FlownTask {
  long long successes = 0, trials = 0;
  double low = 0.0, high = 1.0;
};

/// Plan format 1.1, optional key `statistical_certificate` (idprtl extension, issue 24;
/// include/idprtl/certificate.h, docs/closed_loop.md "Statistical certificate"): how the plan was
/// flown before `solve` reported it, under `chance: closed_loop` with state-dependent noise.
struct StatisticalCertificateRecord {
  int runs = 0;            // flown runs (100..10^6)
  std::uint64_t seed = 0;  // their seed (the solve's)
  double beta = 1e-3;      // one-sided Clopper-Pearson confidence 1 - beta, beta in (0, 0.5)
  int relied_pairs = 0;    // (atom, position) pairs the plan relies on, each tested
  /// The relied pair with the lowest fraction on the true state: its literal, position,
  /// successes of `runs`, and its Clopper-Pearson lower bound at 1 - beta.
  std::string worst_literal;
  int worst_position = -1;
  long long worst_successes = 0;
  double worst_pair_lower_bound = 0.0;
  /// The whole task on the true state: one lap of the loop, and `laps` laps (the laps the
  /// nominal covariance needs to settle; 0 for a plan without loop).
  FlownTask one_lap, all_laps;
  int laps = 0;
  /// Rounds of the loop (1: the first plan passed) and the atoms whose eps the loop tightened
  /// (name, eps the search used).
  int rounds = 1;
  std::vector<std::pair<std::string, double>> tightened;
};

/// The whole plan file.
struct PlanFile {
  std::string format = "idprtl-plan/1";
  std::string spec;  // the spec's `name`
  PlanStatus status = PlanStatus::kUnknown;
  std::string reason;
  std::string proof;         // plan-format 1.1: tag of the infeasibility argument ("" = none)
  std::string proof_detail;  // free text, with `proof`
  std::string formula;  // NNF text
  std::vector<std::vector<std::string>> discrete_cells;  // atom/subformula names per cell
  std::optional<int> discrete_loop;
  std::optional<Plan> plan;  // present iff status is feasible
  PlanStats stats;
  std::optional<StatisticalCertificateRecord> certificate;  // `statistical_certificate`
};

/// Reads a plan file. Throws SpecError (`FILE: KEY: REASON`) on malformed JSON or content;
/// unknown keys are ignored, as the contract says.
PlanFile ReadPlanFile(const std::string& path);
PlanFile ParsePlanFile(const std::string& json_text, const std::string& file_name);

/// Checks that a plan read from `file` fits the problem, throwing SpecError(file, key, reason)
/// (bad input, exit 2 at the command line): input and stated belief sizes, finite numbers, and with `execution.chance: closed_loop` the presence of `feedback_gain` and
/// `estimate_covariances` and their agreement (relative 1e-6, as the beliefs) with the gain and
/// the D recomputed from the inputs; under `execution.noise: expected` (state-dependent noise)
/// the same for `expected_covariances` and `expected_estimate_covariances`.
void CheckPlanFitsProblem(const Problem& problem, const Plan& plan, const std::string& file);

/// Fills plan.feedback_gain and plan.estimates from the problem's controller and the plan's
/// beliefs (computed from the inputs if plan.beliefs is empty), and under
/// `execution.noise: expected` plan.expected_covariances and plan.expected_estimates.
void AttachEstimates(const Problem& problem, Plan* plan);

/// JSON text of a plan file (numbers round-trip exactly).
std::string PlanFileToJson(const PlanFile& file);
/// Writes atomically (temporary file in the same folder, then rename). Throws SpecError
/// naming the path if it cannot be written.
void WritePlanFile(const PlanFile& file, const std::string& path);

/// Writes `text` to `path` atomically. Throws SpecError on failure.
void WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace idprtl
