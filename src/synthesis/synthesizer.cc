// Algorithm 4 (idPRTL): BMC proposes, the feasibility search disposes, failures go back as
// counterexamples (a prefix up to the cell that was not reached, or the exact lasso when only
// the loop failed), bounds deepen inside the discrete layer up to max_bound.
//
// Verdicts: `infeasible` only when the discrete layer proves that no abstract path exists up
// to the bound before any counterexample was added (a search failure is not a proof, so once
// a path has been blocked, running out of paths is `unknown`).

#include "idprtl/synthesis.h"

#include <chrono>
#include <vector>
#include <sstream>
#include <stdexcept>

#include "idprtl/bmc.h"
#include "idprtl/search.h"
#include "idprtl/verify.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string PathText(const Problem& pb, const AbstractPath& path) {
  std::string s;
  for (int k = 0; k < path.size(); ++k) {
    if (k) s += " -> ";
    if (path.loop && *path.loop == k) s += "loop[ ";
    std::string cell;
    for (const std::string& name : CellNames(pb, path.required[k])) cell += (cell.empty() ? "" : ", ") + name;
    s += "{" + cell + "}";
  }
  if (path.loop) s += " ]";
  return s;
}

// Consecutive cells with the same required set ask the search for the same thing twice (the
// index function may stay in a cell as long as it likes), so they are merged before the
// search; `first[j]` is the first original cell of merged cell j. The loop start keeps its
// own merged cell, so that the loop still begins where the discrete path says.
AbstractPath MergeRepeatedCells(const AbstractPath& path, std::vector<int>* first) {
  AbstractPath out;
  out.bound = path.bound;
  first->clear();
  for (int k = 0; k < path.size(); ++k) {
    const bool loop_here = path.loop && *path.loop == k;
    if (k > 0 && !loop_here && path.required[k] == out.required.back()) continue;
    if (loop_here) out.loop = static_cast<int>(out.required.size());
    out.required.push_back(path.required[k]);
    out.labels.push_back(path.labels[k]);
    first->push_back(k);
  }
  return out;
}

}  // namespace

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
  if (max_bound < 1) return *error = "max_bound must be at least 1", false;
  if (samples < 1) return *error = "samples must be at least 1", false;
  return true;
}

Synthesizer::Synthesizer(const Problem& problem, const Options& options)
    : problem_(problem), options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("Synthesizer::Options: " + error);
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
  os << "; " << statistics.total_seconds << " s, " << statistics.iterations << " iteration"
     << (statistics.iterations == 1 ? "" : "s") << ", bound " << statistics.bound;
  return os.str();
}

PlanFile Synthesizer::Result::ToPlanFile(const Problem& problem) const {
  PlanFile f;
  f.spec = problem.name;
  f.status = status == Status::kFeasible     ? PlanStatus::kFeasible
             : status == Status::kInfeasible ? PlanStatus::kInfeasible
                                             : PlanStatus::kUnknown;
  f.reason = status == Status::kFeasible ? "" : message;
  f.formula = problem.FormulaString();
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
  return f;
}

Synthesizer::Result Synthesizer::Solve() {
  const Clock::time_point start = Clock::now();
  Result result;
  Statistics& st = result.statistics;
  auto finish = [&](Status status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    st.total_seconds = Since(start);
    return result;
  };
  auto remaining = [&] { return options_.time_limit - Since(start); };
  auto stopped = [&] { return options_.stop && options_.stop->load(); };

  DiscretePlanner::Options bmc_options;
  bmc_options.max_bound = options_.max_bound;
  bmc_options.initial_bound = std::min(2, options_.max_bound);
  bmc_options.time_budget_seconds = options_.time_limit;
  DiscretePlanner planner(problem_, bmc_options);
  FeasibilitySearch search(problem_);

  for (int iteration = 0;; ++iteration) {
    if (stopped()) return finish(Status::kUnknown, "interrupted");
    if (remaining() <= 0) return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) + " s reached");

    Clock::time_point t = Clock::now();
    planner.set_time_budget(remaining());
    DiscretePlanner::Result proposal = planner.Next();
    st.bmc_seconds += Since(t);
    st.bound = proposal.bound;
    if (proposal.status == DiscretePlanner::Status::kUnknown) {
      if (stopped()) return finish(Status::kUnknown, "interrupted");
      return finish(Status::kUnknown, remaining() <= 0 ? "time limit reached in the discrete layer (" + proposal.message + ")"
                                                       : "discrete layer: " + proposal.message);
    }
    if (proposal.status == DiscretePlanner::Status::kExhausted) {
      if (st.blocked == 0) {
        if (proposal.no_path_at_any_bound)
          return finish(Status::kInfeasible, "the abstraction has no path that satisfies the formula, at any bound");
        return finish(Status::kInfeasible, "no abstract path satisfies the formula up to bound " + std::to_string(proposal.bound));
      }
      return finish(Status::kUnknown, "bound exhausted: every abstract path up to bound " + std::to_string(proposal.bound) +
                                          " failed in the feasibility search (" + std::to_string(st.blocked) +
                                          (st.blocked == 1 ? " counterexample" : " counterexamples") +
                                          "); raise --max-bound or --samples");
    }
    const AbstractPath& proposed = *proposal.path;
    std::vector<int> first_cell;
    const AbstractPath path = MergeRepeatedCells(proposed, &first_cell);

    FeasibilitySearch::Options so;
    so.samples_per_cell = options_.samples;
    so.seed = options_.seed + static_cast<std::uint64_t>(iteration);
    so.time_budget = std::max(1e-3, remaining());
    t = Clock::now();
    FeasibilitySearch::Result found = search.Search(path, so, options_.stop);
    st.search_seconds += Since(t);
    st.iterations = iteration + 1;
    st.tree_nodes += found.vertices;

    Iteration it;
    it.index = iteration + 1;
    it.bound = proposal.bound;
    it.path = PathText(problem_, path);
    it.cells = path.size();
    it.deepest_cell = found.deepest_cell;
    it.vertices = found.vertices;
    it.success = found.success();

    if (found.success()) {
      // The search returns a plan only with VerifyPlan's verdict on exactly that plan (the
      // plan is not changed after it): that verdict is the one given here, rather than a
      // second verification of the same plan (about 0.1 ms of a 0.5 ms reach-avoid solve).
      if (!found.verification || !found.verification->valid)
        throw std::logic_error("internal error: the search returned a plan without a valid verdict of the verifier");
      const VerifyResult& check = *found.verification;
      it.outcome = "feasible";
      it.elapsed = Since(start);
      if (progress_) progress_(it);
      result.plan = found.plan;
      // Plan format 1.1: a closed-loop plan carries F and D (control.h).
      if (problem_.execution.closed_loop() && result.plan) AttachEstimates(problem_, &*result.plan);
      result.path = path;
      return finish(Status::kFeasible, "plan found and verified: " + check.message);
    }
    if (found.status == FeasibilitySearch::Status::kStopped) return finish(Status::kUnknown, "interrupted");
    if (found.status == FeasibilitySearch::Status::kTimeout || remaining() <= 0) {
      it.outcome = "time limit";
      it.elapsed = Since(start);
      if (progress_) progress_(it);
      return finish(Status::kUnknown, "time limit of " + std::to_string(options_.time_limit) +
                                          " s reached while searching an abstract path of " + std::to_string(path.size()) +
                                          " cells (deepest cell reached: " + std::to_string(found.deepest_cell) + ")");
    }
    // Counterexample: the exact lasso when only the loop failed, else the prefix up to the
    // first cell that was not reached.
    // Indices are mapped back from the merged cells to the proposed path's cells.
    const int failed = found.deepest_cell + 1;
    if (found.only_loop_failed || failed >= path.size()) {
      planner.Block(Counterexample::ExactLasso(proposed));
      it.outcome = "lasso blocked (loop not closed)";
    } else {
      planner.Block(Counterexample::Prefix(proposed, first_cell[failed]));
      it.outcome = "prefix blocked at cell " + std::to_string(failed);
    }
    ++st.blocked;
    it.elapsed = Since(start);
    if (progress_) progress_(it);
  }
}

}  // namespace idprtl
