// Belief-space Sparse-RRT along an abstract path (paper Algorithm 2, fSearch) with the
// propagation of Algorithm 3 (LQR steering, loop closing by minimum-norm
// steering). Notation: cells 0..K of the path, R_k = path.required[k], b = N(m, S).
//
// This file holds the driver: the options, FeasibilitySearch::Search with its tree cache and
// steering cache, and SearchCall's iteration loop and last gate (search/search_call.h lists
// the files of the other pieces).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <list>
#include <random>
#include <sstream>
#include <stdexcept>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/search.h"
#include "idprtl/covariance_tests.h"
#include "idprtl/steering.h"
#include "idprtl/verify.h"
#include "search/cell_test.h"
#include "search/convex_steering.h"
#include "control/noise_margin.h"
#include "search/point_index.h"
#include "search/search_call.h"
#include "search/search_tree.h"

namespace idprtl {

using namespace internal::fsearch;

// ---------------------------------------------------------------------------------------------

bool FeasibilitySearch::Options::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (samples_per_cell < 1) return fail("samples_per_cell: must be >= 1");
  if (stall_cells < 0) return fail("stall_cells: must be >= 0");
  if (!(near_radius > 0.0) || !std::isfinite(near_radius))
    return fail("near_radius: must be positive and finite");
  if (!(drain_radius >= 0.0) || !std::isfinite(drain_radius))
    return fail("drain_radius: must be >= 0 and finite");
  if (max_propagation_steps < 1) return fail("max_propagation_steps: must be >= 1");
  if (!(lqr_state_weight > 0.0) || !std::isfinite(lqr_state_weight))
    return fail("lqr_state_weight: must be positive and finite");
  if (!(lqr_input_weight > 0.0) || !std::isfinite(lqr_input_weight))
    return fail("lqr_input_weight: must be positive and finite");
  if (!(noise_margin_eps_factor > 0.0) || !std::isfinite(noise_margin_eps_factor))
    return fail("noise_margin_eps_factor: must be a positive number");
  if (!(next_cell_probability >= 0.0 && next_cell_probability <= 1.0))
    return fail("next_cell_probability: must be in [0, 1]");
  if (!(information_share >= 0.0 && information_share <= 1.0))
    return fail("information_share: must be in [0, 1]");
  if (information_candidates < 1) return fail("information_candidates: must be >= 1");
  if (!(equilibrium_target_probability >= 0.0 && equilibrium_target_probability <= 1.0))
    return fail("equilibrium_target_probability: must be in [0, 1]");
  if (max_closing_steps < 1) return fail("max_closing_steps: must be >= 1");
  if (convex_steering_steps < 1) return fail("convex_steering_steps: must be >= 1");
  if (max_hover_steps < 0) return fail("max_hover_steps: must be >= 0");
  if (loop_start_candidates < 1) return fail("loop_start_candidates: must be >= 1");
  if (max_laps < 1) return fail("max_laps: must be >= 1");
  if (!(time_budget > 0.0)) return fail("time_budget: must be positive");
  if (max_cached_trees < 1) return fail("max_cached_trees: must be >= 1");
  return true;
}

const char* ToString(FeasibilitySearch::Status status) {
  switch (status) {
    case FeasibilitySearch::Status::kFeasible:
      return "feasible";
    case FeasibilitySearch::Status::kExhausted:
      return "exhausted";
    case FeasibilitySearch::Status::kTimeout:
      return "timeout";
    case FeasibilitySearch::Status::kStopped:
      return "stopped";
  }
  return "?";
}

std::string FeasibilitySearch::Result::BriefReport() const {
  std::ostringstream os;
  os << ToString(status) << ": deepest cell " << deepest_cell;
  if (only_loop_failed) os << " (only the loop failed)";
  os << ", " << iterations << " iterations, " << vertices << " vertices (" << active_vertices
     << " active), " << propagations << " propagations (" << empty_propagations << " empty, "
     << drained << " drained), " << seconds << " s";
  if (plan) os << ", plan of " << plan->steps() << " steps";
  return os.str();
}

// ---------------------------------------------------------------------------------------------

namespace {
// Under closed_loop the steering aims its inputs inside the bounds tightened by the back-off
// of the executed input at a typical D (the largest on the way to the limit of S and D hovering
// at the initial mean, plus 10%);
// the walk then checks the exact back-off with each belief's own D. Unchanged under mlo, or
// where the tightened bounds would leave no room.
Problem SteeringProblem(const Problem& pb, const ChanceModel& chance) {
  if (!chance.closed_loop() || pb.input_bounds.H.rows() == 0) return pb;
  BeliefDynamics dyn(pb);
  Eigen::MatrixXd S = pb.initial.covariance, D = Eigen::MatrixXd::Zero(pb.system.n(), pb.system.n());
  Eigen::MatrixXd S2, D2;
  // The largest back-off on the way (D can overshoot its limit while S settles), plus 10%.
  Eigen::VectorXd backoff = Eigen::VectorXd::Zero(pb.input_bounds.H.rows());
  for (int k = 0; k < 2000; ++k) {
    dyn.CovarianceStep(S, pb.initial.mean, &S2);
    chance.EstimateStep(D, S, S2, &D2);
    const bool settled = ScaledChange(S2, S) <= 1e-9 && ScaledChange(D2, D) <= 1e-9;  // scale-free
    S.swap(S2);
    D.swap(D2);
    if (!D.allFinite()) return pb;
    backoff = backoff.cwiseMax(chance.InputBackoff(D));
    if (settled) break;
  }
  backoff *= 1.1;
  Problem out = pb;
  InputBounds& b = out.input_bounds;
  b.c -= backoff;
  if (b.is_box) {
    const int m = pb.system.m();
    for (int i = 0; i < m; ++i) {
      b.upper(i) -= backoff(2 * i);
      b.lower(i) += backoff(2 * i + 1);
      if (!(b.lower(i) < b.upper(i))) return pb;
    }
  } else {
    try {
      InputProjector check(b);
    } catch (const std::exception&) {
      return pb;
    }
  }
  return out;
}

}  // namespace

struct FeasibilitySearch::Impl {
  explicit Impl(const Problem& pb)
      : problem(pb),
        units(internal::ComputeSearchUnits(problem)),
        dynamics(problem),
        equilibria(problem.system.A, problem.system.B, units.state_factor, units.input_factor),
        projector(problem.input_bounds) {
    // Fail early (and as documented) for a system LQR cannot steer; the default weights'
    // steering is kept for the searches.
    Steering(LqrWeights{});
  }

  // The steering for these LQR weights (on the steering problem: SteeringProblem), built on
  // first use and kept: its LQR gain, and its dynamics' covariance memory, serve every later
  // call of Search with the same weights.
  struct SteeringEntry {
    LqrWeights weights;
    InputBounds bounds;  // the steering's input bounds (tightened under closed_loop)
    std::unique_ptr<BeliefSteering> steering;
  };
  const SteeringEntry& Steering(LqrWeights w) {
    // In the search's units (search_units.h): Q = w_x D_x^2, R = w_u D_u^2.
    w.state_scale = units.state_factor;
    w.input_scale = units.input_factor;
    for (const SteeringEntry& e : steerings)
      if (e.weights.state == w.state && e.weights.input == w.input) return e;
    const Problem steering_problem = SteeringProblem(problem, ChanceModel(problem));
    SteeringEntry e{w, steering_problem.input_bounds,
                    std::make_unique<BeliefSteering>(steering_problem, w)};
    steerings.push_back(std::move(e));
    return steerings.back();
  }

  Problem problem;
  internal::SearchUnits units;  // before the members built with it
  BeliefDynamics dynamics;
  EquilibriumSet equilibria;
  InputProjector projector;
  std::list<SteeringEntry> steerings;  // (a list: references stay valid)
  std::list<std::unique_ptr<Tree>> cache;  // most recently used first

  Result Run(const AbstractPath& path, const Options& options, const std::atomic<bool>* stop);
};

namespace internal {
namespace fsearch {

// The last gate: the plan is simulated and verified; only a valid plan becomes the result.
bool SearchCall::Accept(Plan plan) {
  // With the steering's dynamics: the covariances along the branch are in its cache already.
  plan.beliefs = SimulatePlan(steering_.dynamics(), pb_.initial, plan.inputs);
  VerifyResult check = VerifyPlan(pb_, plan);
  if (!check.valid) {
    ++result_.verification_failures;
    result_.message = "a candidate plan failed verification (" + check.message + ")";
    return false;
  }
  result_.plan = std::move(plan);
  result_.verification = std::move(check);
  return true;
}

void SearchCall::Run() {
  const int max_iterations = static_cast<int>(std::min<long long>(
      static_cast<long long>(opt_.samples_per_cell) * (K_ + 1), std::numeric_limits<int>::max()));
  // The tree may already hold vertices in cell K (a reused tree, or the root when K = 0): give
  // the loop (or the finite path) a chance from its most recent active ones first.
  {
    std::vector<int> in_last;
    for (int v = static_cast<int>(tree_.vertices.size()) - 1; v >= 0 && in_last.size() < 20; --v) {
      const Vertex& vx = tree_.vertices[v];
      if (vx.alive && vx.active && vx.cell == K_) in_last.push_back(v);
    }
    for (int v : in_last) {
      if (OutOfTime()) break;
      if (!path_.loop) {
        Plan plan;
        Branch(v, &plan.inputs, &plan.cells);
        if (Accept(std::move(plan))) done_ = true;
      } else if (TryCloseLoop(v)) {
        done_ = true;
      }
      if (done_) break;
    }
  }
  std::vector<double> query(2 * n_, 0.0);
  int it = 0;
  // Stall: iterations since the deepest cell last grew (Options::stall_cells).
  const long long stall_limit = static_cast<long long>(opt_.stall_cells) * opt_.samples_per_cell;
  int deepest_seen = result_.deepest_cell, deepest_at = 0;
  bool stalled = false;
  for (; it < max_iterations && !done_; ++it) {
    if (OutOfTime()) break;
    if (stall_limit > 0) {
      if (result_.deepest_cell > deepest_seen) {
        deepest_seen = result_.deepest_cell;
        deepest_at = it;
      } else if (it - deepest_at >= stall_limit) {
        stalled = true;
        break;
      }
    }
    // Sample (Algorithm 2 line 4): a cell k by 1 / (active vertices in k); the target mean in
    // cell k or k + 1 (Algorithm 3 line 10). The sample is the certain belief N(m, 0), so
    // BestNearest favours certain vertices of cell k near it.
    const int cell = ChooseCell();
    int target_cell = cell;
    if (cell < K_ && Uniform() < opt_.next_cell_probability) target_cell = cell + 1;
    std::optional<Eigen::VectorXd> target = SampleMean(target_cell);
    if (!target) continue;
    std::fill(query.begin(), query.end(), 0.0);
    for (int j = 0; j < n_; ++j) query[j] = units_.state_factor(j) * (*target)(j);  // the search's units
    const int vertex = BestNearest(cell, query);
    if (vertex < 0) continue;
    Expand(vertex, target_cell, std::move(*target));
  }
  result_.iterations = it;
  if (done_) {
    result_.status = FeasibilitySearch::Status::kFeasible;
    std::ostringstream os;
    os << "plan of " << result_.plan->steps() << " steps";
    if (result_.plan->loop_start) os << ", loop from step " << *result_.plan->loop_start;
    result_.message = os.str();
  } else {
    result_.status = stopped_     ? FeasibilitySearch::Status::kStopped
                     : timed_out_ ? FeasibilitySearch::Status::kTimeout
                                  : FeasibilitySearch::Status::kExhausted;
    std::ostringstream os;
    os << (stopped_     ? "stopped"
           : timed_out_ ? "time budget exhausted"
           : stalled    ? "stalled (no deeper cell in " + std::to_string(stall_limit) + " iterations)"
                        : "samples exhausted")
       << " after " << it << " iterations; deepest cell " << result_.deepest_cell << " of " << K_;
    if (result_.deepest_cell == K_ && path_.loop) os << "; the loop could not be closed";
    if (result_.verification_failures > 0) os << "; " << result_.message;
    result_.message = os.str();
    result_.only_loop_failed = path_.loop.has_value() && result_.deepest_cell == K_;
  }
}

}  // namespace fsearch
}  // namespace internal

// ---------------------------------------------------------------------------------------------

FeasibilitySearch::FeasibilitySearch(const Problem& problem)
    : impl_(std::make_unique<Impl>(problem)) {}
FeasibilitySearch::~FeasibilitySearch() = default;
FeasibilitySearch::FeasibilitySearch(FeasibilitySearch&&) noexcept = default;
FeasibilitySearch& FeasibilitySearch::operator=(FeasibilitySearch&&) noexcept = default;

const Problem& FeasibilitySearch::problem() const { return impl_->problem; }
void FeasibilitySearch::ClearCache() { impl_->cache.clear(); }

FeasibilitySearch::Result FeasibilitySearch::Search(const AbstractPath& path,
                                                    const Options& options,
                                                    const std::atomic<bool>* stop) {
  return impl_->Run(path, options, stop);
}

namespace {

void CheckPath(const Problem& pb, const AbstractPath& path) {
  if (path.required.empty()) throw std::invalid_argument("abstract path: no cells");
  if (path.loop && (*path.loop < 0 || *path.loop >= path.size()))
    throw std::invalid_argument("abstract path: loop " + std::to_string(*path.loop) +
                                " is out of range (the path has " + std::to_string(path.size()) +
                                " cells)");
  for (int k = 0; k < path.size(); ++k)
    for (int node : path.required[k])
      if (node < 0 || node >= pb.formula.size() || !pb.formula.IsPropositional(node))
        throw std::invalid_argument("abstract path: required[" + std::to_string(k) +
                                    "] holds node " + std::to_string(node) +
                                    ", which is not a propositional node of the formula");
}

void AddCells(Tree* tree, int count, int dim) {
  while (static_cast<int>(tree->cells.size()) < count) {
    Cell c;
    c.active = std::make_unique<internal::PointIndex>(dim);
    c.witnesses = std::make_unique<internal::PointIndex>(dim);
    tree->cells.push_back(std::move(c));
  }
}

}  // namespace

FeasibilitySearch::Result FeasibilitySearch::Impl::Run(const AbstractPath& path,
                                                       const Options& options,
                                                       const std::atomic<bool>* stop) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("FeasibilitySearch::Options: " + why);
  CheckPath(problem, path);
  const auto start = Clock::now();
  const int dim = 2 * problem.system.n();
  Result result;

  // The cached tree with the longest shared required-set prefix.
  std::unique_ptr<Tree> tree;
  int shared = 0;
  if (options.reuse_trees) {
    auto best = cache.end();
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      int j = 0;
      const auto& req = (*it)->required;
      while (j < path.size() && j < static_cast<int>(req.size()) && req[j] == path.required[j]) ++j;
      if (j > shared && (*it)->deadlines == options.deadlines) {  // (its vertices' deadline bits)
        shared = j;
        best = it;
      }
    }
    if (best != cache.end()) {
      // A restart drops the tree it would continue (the other kept trees stay).
      if (!options.restart) tree = std::move(*best);
      cache.erase(best);
    }
  } else {
    cache.clear();
  }
  if (tree) {
    // Keep cells 0..shared-1: their vertices were checked against R_0..R_{shared-1} only.
    for (size_t v = 0; v < tree->vertices.size(); ++v) {
      Vertex& vx = tree->vertices[v];
      if (vx.alive && vx.cell >= shared) {
        vx.alive = false;
        vx.active = false;
        vx.inputs.clear();
        --tree->alive;
        if (vx.parent >= 0) --tree->vertices[vx.parent].children;
      }
    }
    tree->cells.resize(shared);
    result.reused_cells = shared;
    result.reused_vertices = tree->alive;
  } else {
    tree = std::make_unique<Tree>();
  }
  AddCells(tree.get(), path.size(), dim);
  tree->required = path.required;
  tree->deadlines = options.deadlines;
  std::optional<DeadlinePrune> prune;
  if (options.deadlines) prune.emplace(*options.deadlines);
  if (tree->vertices.empty()) {
    // A fresh tree: the root is the initial belief in cell 0, the first witness of cell 0.
    Vertex root;
    root.belief = problem.initial;
    if (problem.execution.closed_loop())  // D[0] = 0: position 0 is labelled on S0
      root.estimate = Eigen::MatrixXd::Zero(problem.system.n(), problem.system.n());
    root.cost = VertexCost(root.belief, units.state_factor, 0);
    if (prune) root.deadline_met = prune->Met(root.belief.mean, 0);
    root.active = true;
    std::vector<double> p;
    Embed(root.belief, units.state_factor, &p);
    Cell& c0 = tree->cells[0];
    c0.witnesses->Add(p.data(), 0);
    c0.representative.push_back(0);
    root.active_point = c0.active->Add(p.data(), 0);
    tree->vertices.push_back(std::move(root));
    tree->alive = 1;
  }

  bool initial_ok = true;
  for (int node : path.required[0])
    if (!HoldsAtBelief(problem, node, problem.initial)) initial_ok = false;
  if (!initial_ok) {
    result.status = Status::kExhausted;
    result.deepest_cell = -1;
    result.message = "the initial belief does not satisfy the required set of cell 0";
  } else {
    for (const Vertex& vx : tree->vertices)
      if (vx.alive) result.deepest_cell = std::max(result.deepest_cell, vx.cell);
    LqrWeights weights;
    weights.state = options.lqr_state_weight;
    weights.input = options.lqr_input_weight;
    const SteeringEntry& steering = Steering(weights);
    SearchCall call(problem, dynamics, equilibria, projector, steering.bounds, *steering.steering, units,
                    path, options, stop, tree.get(), &result, prune ? &*prune : nullptr);
    call.Run();
    // The noise margin is the search's preference, not the contract: when the search with it
    // finds no plan, the same tree (its vertices hold on S + D as well) grows on without it.
    const double left = options.time_budget - std::chrono::duration<double>(Clock::now() - start).count();
    if (call.margin_active() && !call.expected_noise() && options.noise_margin_fallback && result.status == Status::kExhausted && left > 0) {
      FeasibilitySearch::Options plain = options;
      plain.noise_margin = false;
      plain.time_budget = left;
      plain.seed = options.seed ^ 0x5bd1e995ULL;
      const std::string with_margin = result.message;
      SearchCall again(problem, dynamics, equilibria, projector, steering.bounds, *steering.steering, units,
                       path, plain, stop, tree.get(), &result, prune ? &*prune : nullptr);
      again.Run();
      result.margin_fallback = true;
      result.message = "with the noise margin: " + with_margin + "; without it: " + result.message;
    }
  }
  result.vertices = tree->alive;
  long long active = 0;
  for (const Cell& c : tree->cells) active += c.active->size();
  result.active_vertices = active;
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (options.reuse_trees) {
    cache.push_front(std::move(tree));
    while (static_cast<int>(cache.size()) > options.max_cached_trees) cache.pop_back();
  }
  return result;
}

}  // namespace idprtl
