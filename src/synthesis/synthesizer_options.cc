// The synthesizer's options (their defaults from a spec and their check) and its result's
// reports (the brief line and the plan file of the contract): what Solve does is in
// synthesizer.cc.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "idprtl/abstract_path.h"
#include "idprtl/control.h"
#include "idprtl/synthesis.h"

namespace idprtl {

const char* ToString(Synthesizer::Status status) {
  switch (status) {
    case Synthesizer::Status::kFeasible: return "feasible";
    case Synthesizer::Status::kInfeasible: return "infeasible";
    case Synthesizer::Status::kUnknown: return "unknown";
  }
  return "unknown";
}

Synthesizer::Options Synthesizer::Options::FromProblem(const Problem& problem) {
  Options o;
  const SolverSettings& s = problem.solver;
  if (s.seed) o.seed = *s.seed;
  if (s.time_limit) o.time_limit = *s.time_limit;
  if (s.max_bound) o.max_bound = *s.max_bound;
  if (s.samples) o.samples = *s.samples;
  return o;
}

bool Synthesizer::Options::IsValid(std::string* error) const {
  if (!(time_limit > 0)) return *error = "time_limit must be positive", false;
  if (max_bound < 0) return *error = "max_bound must be at least 1 (or 0: automatic)", false;
  if (max_iterations < 0) return *error = "max_iterations must be at least 1 (or 0: no limit)", false;
  if (samples < 1) return *error = "samples must be at least 1", false;
  if (rrt_first_samples < 0) return *error = "rrt_first_samples must be non-negative", false;
  if (!(noise_margin_eps_factor > 0) || !std::isfinite(noise_margin_eps_factor))
    return *error = "noise_margin_eps_factor must be a positive number", false;
  if (margin_only_attempts < 0) return *error = "margin_only_attempts must be non-negative", false;
  if (restart_unit < 0) return *error = "restart_unit must be non-negative", false;
  if (!(information_share >= 0.0 && information_share <= 1.0))
    return *error = "information_share must be in [0, 1]", false;
  if (refine_after_searches < 1) return *error = "refine_after_searches must be at least 1", false;
  if (threads < 0 || threads > 256) return *error = "threads must be in 1..256 (or 0: automatic)", false;
  if (statistical_runs < 100 || statistical_runs > 1000000)
    return *error = "statistical_runs must be in 100..1000000", false;
  if (!(statistical_beta > 0.0 && statistical_beta < 0.5))
    return *error = "statistical_beta must be in (0, 0.5)", false;
  if (statistical_rounds < 1) return *error = "statistical_rounds must be at least 1", false;
  return true;
}


std::string Synthesizer::Result::BriefReport() const {
  std::ostringstream os;
  os.precision(3);
  os << ToString(status);
  if (plan) {
    os << ": " << plan->steps() << " steps, ";
    if (plan->loop_start) os << "loop from step " << *plan->loop_start;
    else os << "no loop";
  } else if (!message.empty()) {
    os << ": " << message;
  }
  if (!proof.empty()) os << " [proof: " << proof << (proof_detail.empty() ? "" : ": " + proof_detail) << "]";
  os << "; " << statistics.total_seconds << " s, " << statistics.iterations << " iteration"
     << (statistics.iterations == 1 ? "" : "s") << ", bound " << statistics.bound;
  if (certificate) {
    // The flown whole task (issue 24 item 4): where users look.
    const StatisticalCertificateRecord& c = *certificate;
    auto task = [&](const FlownTask& t) {
      std::ostringstream s;
      s.setf(std::ios::fixed);
      s.precision(3);
      s << (t.trials ? static_cast<double>(t.successes) / t.trials : 0.0) << " [" << t.low << ", " << t.high << "]";
      return s.str();
    };
    os << "; flown task success " << task(c.one_lap) << " one lap";
    if (c.laps > 1) os << ", " << task(c.all_laps) << " over " << c.laps << " laps";
    os << " (" << c.runs << " runs, " << c.relied_pairs << " relied pairs pass at 1 - beta = " << 1.0 - c.beta << ")";
  }
  return os.str();
}

PlanFile Synthesizer::Result::ToPlanFile(const Problem& problem) const {
  PlanFile f;
  f.spec = problem.name;
  f.status = status == Status::kFeasible     ? PlanStatus::kFeasible
             : status == Status::kInfeasible ? PlanStatus::kInfeasible
                                             : PlanStatus::kUnknown;
  f.reason = status == Status::kFeasible ? "" : message;
  if (status == Status::kInfeasible) {
    f.proof = proof;
    f.proof_detail = proof_detail;
  }
  f.formula = problem.FormulaString();
  if (status == Status::kFeasible) f.certificate = certificate;
  if (path) {
    for (const auto& cell : path->required) f.discrete_cells.push_back(CellNames(problem, cell));
    f.discrete_loop = path->loop;
  }
  if (status == Status::kFeasible) {
    f.plan = plan;
    if (problem.execution.closed_loop() && f.plan && f.plan->estimates.empty())
      AttachEstimates(problem, &*f.plan);
  }
  f.stats.bound = statistics.bound;
  f.stats.iterations = statistics.iterations;
  f.stats.tree_nodes = statistics.tree_nodes;
  f.stats.bmc_seconds = statistics.bmc_seconds;
  f.stats.search_seconds = statistics.search_seconds;
  f.stats.total_seconds = statistics.total_seconds;
  f.stats.stage = statistics.stage;
  f.stats.convex_seconds = statistics.convex_seconds;
  f.stats.convex_program = statistics.convex_program;
  f.stats.horizon_milps = statistics.horizon_milps;
  f.stats.refinements = statistics.refinements;
  f.stats.emptiness_seconds = statistics.emptiness_seconds;
  f.stats.restarts = statistics.restarts;
  f.stats.retried_paths = statistics.retried_paths;
  f.stats.proof_thread_seconds = statistics.proof_thread_seconds;
  f.stats.certificate_seconds = statistics.certificate_seconds;
  f.stats.other_seconds = statistics.other_seconds;
  f.stats.decomposition_groups = statistics.decomposition_groups;
  f.stats.decomposed = statistics.decomposed;
  return f;
}


}  // namespace idprtl
