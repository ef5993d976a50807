// Belief-space Sparse-RRT along an abstract path (paper Algorithm 2, fSearch) with the
// propagation of Algorithm 3 (LQR then belief-LQR steering, loop closing by minimum-norm
// steering). Notation: cells 0..K of the path, R_k = path.required[k], b = N(m, S).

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

namespace idprtl {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// One-cell loop closing: equilibria sampled per attempt, and how many of the best are tried.
constexpr int kSampledEquilibria = 8;
constexpr int kTriedEquilibria = 3;

// A vertex of the search tree: the belief at the end of the segment from its parent. All
// positions of the segment but the last are in the parent's cell; the last is in `cell`.
struct Vertex {
  int parent = -1;
  int cell = 0;
  int depth = 0;  // position of the vertex in the run (steps from the root)
  Belief belief;
  Eigen::MatrixXd estimate;             // D (closed_loop only; empty under mlo)
  Eigen::MatrixXd margin;               // the noise margin's Sigma (noise_margin.h; empty if inactive)
  std::vector<Eigen::VectorXd> inputs;  // the segment from the parent
  double cost = 0.0;
  bool alive = true;
  bool active = false;
  int children = 0;
  std::size_t active_point = 0;  // id in the cell's active index while active
};

struct Cell {
  std::unique_ptr<internal::PointIndex> active;     // active vertices
  std::unique_ptr<internal::PointIndex> witnesses;  // Drain's witnesses
  std::vector<int> representative;                  // per witness: its vertex, or -1
};

// A tree valid for the required-set prefix `required` (its cells 0..size-1).
struct Tree {
  std::vector<std::vector<int>> required;
  std::vector<Vertex> vertices;
  std::vector<Cell> cells;
  long long alive = 0;
};

// Bounding box of the means at which a propositional node can hold (axis-aligned literals
// only; others leave the box unbounded). An empty box has lower > upper somewhere.
void NodeBox(const Problem& pb, int node, Eigen::VectorXd* lower, Eigen::VectorXd* upper) {
  const int n = pb.system.n();
  const FormulaNode& f = pb.formula.node(node);
  lower->setConstant(n, -kInfinity);
  upper->setConstant(n, kInfinity);
  switch (f.kind) {
    case NodeKind::kTrue:
      return;
    case NodeKind::kFalse:
      lower->setConstant(n, 1.0);
      upper->setConstant(n, -1.0);
      return;
    case NodeKind::kLiteral: {
      const Atom& atom = pb.atoms[f.literal.atom];
      int nonzero = -1, count = 0;
      for (int j = 0; j < n; ++j)
        if (atom.h(j) != 0.0) {
          nonzero = j;
          ++count;
        }
      if (count != 1) return;
      // Holds at a mean iff h_j x_j < a (negated: h_j x_j > a).
      const double bound = atom.a / atom.h(nonzero);
      const bool upper_bound = (atom.h(nonzero) > 0.0) != f.literal.negated;
      if (upper_bound)
        (*upper)(nonzero) = bound;
      else
        (*lower)(nonzero) = bound;
      return;
    }
    case NodeKind::kAnd:
    case NodeKind::kOr: {
      Eigen::VectorXd l1, u1, l2, u2;
      NodeBox(pb, f.left, &l1, &u1);
      NodeBox(pb, f.right, &l2, &u2);
      if (f.kind == NodeKind::kAnd) {
        *lower = l1.cwiseMax(l2);
        *upper = u1.cwiseMin(u2);
      } else {
        const bool empty1 = (l1.array() > u1.array()).any();
        const bool empty2 = (l2.array() > u2.array()).any();
        if (empty1) {
          *lower = l2;
          *upper = u2;
          return;
        }
        if (empty2) {
          *lower = l1;
          *upper = u1;
          return;
        }
        *lower = l1.cwiseMin(l2);
        *upper = u1.cwiseMax(u2);
      }
      return;
    }
    default:
      return;  // not propositional; rejected by the path check
  }
}

// The embedding of a belief for the nearest-neighbour index: [m; sqrt(diag S)]. Its Euclidean
// distance is the 2-Wasserstein distance between the product-of-marginals Gaussians, a lower
// bound of the 2-Wasserstein distance of the beliefs (any coupling of the joints couples the
// marginals). In the spec's units: the search is not invariant to a change of units (its
// verdicts are; docs/semantics.md, "Units").
void Embed(const Belief& b, std::vector<double>* point) {
  const int n = static_cast<int>(b.mean.size());
  point->resize(2 * n);
  for (int i = 0; i < n; ++i) {
    (*point)[i] = b.mean(i);
    (*point)[n + i] = std::sqrt(std::max(0.0, b.covariance(i, i)));
  }
}

double VertexCost(const Belief& b, int depth) {
  // Feasibility, not optimality, is the goal: the representative of a witness is the most
  // certain belief near it; the step count only breaks ties.
  return b.covariance.trace() + 1e-6 * depth;
}

}  // namespace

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
  if (!(belief_lqr_weight >= 0.0) || !std::isfinite(belief_lqr_weight))
    return fail("belief_lqr_weight: must be >= 0 and finite");
  if (!(belief_lqr_max_shift > 0.0) || !std::isfinite(belief_lqr_max_shift))
    return fail("belief_lqr_max_shift: must be positive and finite");
  if (!(belief_lqr_running_weight >= 0.0) || !std::isfinite(belief_lqr_running_weight))
    return fail("belief_lqr_running_weight: must be >= 0 and finite");
  if (belief_lqr_iterations < 1) return fail("belief_lqr_iterations: must be at least 1");
  if (!(noise_margin_eps_factor > 0.0) || !std::isfinite(noise_margin_eps_factor))
    return fail("noise_margin_eps_factor: must be a positive number");
  if (!(next_cell_probability >= 0.0 && next_cell_probability <= 1.0))
    return fail("next_cell_probability: must be in [0, 1]");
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
        dynamics(problem),
        equilibria(problem.system.A, problem.system.B),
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
  const SteeringEntry& Steering(const LqrWeights& w) {
    for (const SteeringEntry& e : steerings)
      if (e.weights.state == w.state && e.weights.input == w.input) return e;
    const Problem steering_problem = SteeringProblem(problem, ChanceModel(problem));
    SteeringEntry e{w, steering_problem.input_bounds,
                    std::make_unique<BeliefSteering>(steering_problem, w)};
    steerings.push_back(std::move(e));
    return steerings.back();
  }

  Problem problem;
  BeliefDynamics dynamics;
  EquilibriumSet equilibria;
  InputProjector projector;
  std::list<SteeringEntry> steerings;  // (a list: references stay valid)
  std::list<std::unique_ptr<Tree>> cache;  // most recently used first

  Result Run(const AbstractPath& path, const Options& options, const std::atomic<bool>* stop);
};

namespace {

// Everything one call of Search works with.
class SearchCall {
 public:
  SearchCall(const Problem& problem, const BeliefDynamics& dynamics,
             const EquilibriumSet& equilibria, const InputProjector& projector,
             const InputBounds& steer_bounds, const BeliefSteering& steering,
             const AbstractPath& path, const FeasibilitySearch::Options& options,
             const std::atomic<bool>* stop, Tree* tree, FeasibilitySearch::Result* result)
      : pb_(problem),
        dynamics_(dynamics),
        equilibria_(equilibria),
        projector_(projector),
        path_(path),
        opt_(options),
        stop_(stop),
        tree_(*tree),
        result_(*result),
        chance_(problem),
        // Under execution.noise: expected the margin is the contract (always on, at the spec's
        // chances, no fallback); else the search's option.
        margin_(problem, chance_, options.noise_margin || chance_.expected_noise()),
        steer_bounds_(steer_bounds),
        steering_(steering),
        rng_(options.seed),
        n_(problem.system.n()),
        K_(path.size() - 1),
        start_(Clock::now()) {
    // Sampling boxes of the cells: the state bounds cut by the axis-aligned literals that the
    // required sets force; infinite bounds are replaced by a window around the initial mean.
    boxes_lower_.resize(K_ + 1);
    boxes_upper_.resize(K_ + 1);
    tests_.reserve(K_ + 1);
    for (int k = 0; k <= K_; ++k) tests_.emplace_back(pb_, path_.required[k]);
    if (opt_.convex_steering && !chance_.closed_loop() && !pb_.system.noise.state_dependent())
      for (int k = 0; k <= K_; ++k) convex_cells_.push_back(internal::ConvexCellLiterals(pb_, path_.required[k]));
    if (chance_.expected_noise()) {
      // The contract's chances on S~ + D~: the cells' own tests.
      margin_tests_ = tests_;
    } else if (margin_.active()) {
      // The margin's atoms at chance 1 - noise_margin_eps_factor eps (each atom's own eps).
      margin_problem_ = std::make_unique<Problem>(pb_);
      for (Atom& atom : margin_problem_->atoms)
        atom.q = ChanceQuantile(std::min(0.5, options.noise_margin_eps_factor * atom.eps));
      margin_tests_.reserve(K_ + 1);
      for (int k = 0; k <= K_; ++k) margin_tests_.emplace_back(*margin_problem_, path_.required[k]);
    }
    for (int k = 0; k <= K_; ++k) {
      Eigen::VectorXd lo = pb_.state_bounds.lower, hi = pb_.state_bounds.upper;
      for (int node : path_.required[k]) {
        Eigen::VectorXd l, u;
        NodeBox(pb_, node, &l, &u);
        lo = lo.cwiseMax(l);
        hi = hi.cwiseMin(u);
      }
      for (int j = 0; j < n_; ++j) {
        const double m0 = pb_.initial.mean(j);
        const double window = 10.0 + 10.0 * std::abs(m0);
        if (!std::isfinite(lo(j))) lo(j) = std::min(m0, hi(j)) - window;
        if (!std::isfinite(hi(j))) hi(j) = std::max(m0, lo(j)) + window;
      }
      boxes_lower_[k] = lo;
      boxes_upper_[k] = hi;
    }
  }

  void Run();
  bool margin_active() const { return margin_.active(); }
  bool expected_noise() const { return chance_.expected_noise(); }

 private:
  // R_cell at b (the compiled required sets give HoldsAtBelief's truth values).
  bool Holds(int cell, const Belief& b) const { return tests_[cell].Holds(b.mean, b.covariance); }
  // R_cell on the chance covariance (S + D under closed_loop).
  bool HoldsChance(int cell, const Eigen::VectorXd& mean, const Eigen::MatrixXd& chance) const {
    return tests_[cell].Holds(mean, chance);
  }
  bool HoldsChance(int cell, const Belief& b, const Eigen::MatrixXd& D) const {
    if (!chance_.closed_loop()) return Holds(cell, b);
    chance_.Covariance(b.covariance, D, &chance_scratch_);
    return HoldsChance(cell, b.mean, chance_scratch_);
  }
  // Robustness of R_cell at b: literal margins, min over and, max over or, min over the set.
  double Robustness(int cell, const Belief& b) const {
    double r = kInfinity;
    for (int node : path_.required[cell]) r = std::min(r, NodeRobustness(node, b));
    return r;
  }
  double NodeRobustness(int node, const Belief& b) const {
    const FormulaNode& f = pb_.formula.node(node);
    switch (f.kind) {
      case NodeKind::kTrue:
        return kInfinity;
      case NodeKind::kFalse:
        return -kInfinity;
      case NodeKind::kLiteral:
        return LiteralMargin(pb_.atoms[f.literal.atom], f.literal.negated, b.mean, b.covariance);
      case NodeKind::kAnd:
        return std::min(NodeRobustness(f.left, b), NodeRobustness(f.right, b));
      case NodeKind::kOr:
        return std::max(NodeRobustness(f.left, b), NodeRobustness(f.right, b));
      default:
        return -kInfinity;
    }
  }
  bool HoldsMean(int cell, const Eigen::VectorXd& m) const { return tests_[cell].HoldsAtMean(m); }
  bool OutOfTime() {
    if (stop_ && stop_->load(std::memory_order_relaxed)) {
      stopped_ = true;
      return true;
    }
    if (Seconds() > opt_.time_budget) {
      timed_out_ = true;
      return true;
    }
    return false;
  }
  double Seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double Uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  std::optional<Eigen::VectorXd> SampleMean(int cell);
  int ChooseCell();
  int BestNearest(int cell, const std::vector<double>& query);
  void Expand(int vertex, int target_cell, Eigen::VectorXd target);
  // Options::convex_steering: one LP into the next cell (convex_steering.h); false if it does
  // not apply or no number of steps works.
  bool ConvexSteer(int vertex, int cell, const Eigen::VectorXd& target);
  // `known_D` (closed_loop): D along the run, computed by the steering's stop test.
  // `stop_tested` (mlo): the run was cut by WalkStopsAt, which returned false at every belief
  // but possibly the last (`last_stops` says what it returned there).
  void Walk(int vertex, int cell, const SteeringRun& run, std::vector<Eigen::MatrixXd>* known_D = nullptr,
            bool stop_tested = false, bool last_stops = true);
  bool WalkStopsAt(int cell, const Belief& b, const Eigen::MatrixXd& D) const;
  int AddVertex(int parent, int cell, const Belief& b, const Eigen::MatrixXd& D,
                const std::vector<Eigen::VectorXd>& inputs, const Eigen::MatrixXd* margin = nullptr);
  // The noise margin (noise_margin.h): R_cell on Sigma's true-state block, and the executed
  // input's back-off on its filter-mean block; true when the margin is inactive.
  bool MarginHolds(int cell, const Eigen::VectorXd& mean, const Eigen::MatrixXd& Sigma) const {
    if (!margin_.active()) return true;
    margin_scratch_ = margin_.State(Sigma);
    return margin_tests_[cell].Holds(mean, margin_scratch_);
  }
  bool MarginInputsHold(const Eigen::VectorXd& u, const Eigen::MatrixXd& Sigma) const {
    if (!margin_.active()) return true;
    margin_scratch_ = margin_.Estimate(Sigma);
    return chance_.InputsHold(u, margin_scratch_);
  }
  // Sigma at vertex v (computed along its branch if the vertex does not carry it).
  const Eigen::MatrixXd& VertexMargin(int v);
  void MakeInactive(int v);
  void Prune(int v);
  void InsertActive(int v);

  // Run positions of the branch root..v.
  void Branch(int v, std::vector<Eigen::VectorXd>* inputs, std::vector<int>* cells) const;
  // Loop closing from the end of a branch (its inputs and index function, ending in cell K).
  bool TryCloseLoop(int v);
  bool TryCloseLoop(const std::vector<Eigen::VectorXd>& inputs, const std::vector<int>& cells);
  bool CloseOneCellLoop(const std::vector<Eigen::VectorXd>& inputs, const std::vector<int>& cells);
  bool CloseLoopTo(const std::vector<Eigen::VectorXd>& inputs, const std::vector<int>& cells,
                   const std::vector<Belief>& beliefs, int l);
  bool SteerExactly(const Belief& from, const Eigen::VectorXd& to, int cell,
                    std::vector<Eigen::VectorXd>* inputs, std::vector<Belief>* beliefs);
  bool LapsHold(const Plan& plan, const std::vector<Belief>& beliefs);
  bool ClosedLoopPrefixHolds(const Plan& plan, const std::vector<Belief>& beliefs,
                             std::vector<Eigen::MatrixXd>* estimates);
  bool Accept(Plan plan);

  const Problem& pb_;
  const BeliefDynamics& dynamics_;
  const EquilibriumSet& equilibria_;
  const InputProjector& projector_;
  const AbstractPath& path_;
  const FeasibilitySearch::Options& opt_;
  const std::atomic<bool>* stop_;
  Tree& tree_;
  FeasibilitySearch::Result& result_;
  ChanceModel chance_;
  internal::NoiseMargin margin_;  // search-side noise margin (closed_loop, state-dependent noise)
  const InputBounds& steer_bounds_;  // the steering's input bounds (tightened under closed_loop)
  const BeliefSteering& steering_;
  std::mt19937_64 rng_;
  const int n_;
  const int K_;
  const Clock::time_point start_;
  std::vector<Eigen::VectorXd> boxes_lower_, boxes_upper_;
  std::vector<internal::CellTest> tests_;  // per cell: R_k compiled
  std::unique_ptr<Problem> margin_problem_;       // the atoms at the margin's chance level
  std::vector<internal::CellTest> margin_tests_;  // per cell: R_k on margin_problem_
  bool stopped_ = false, timed_out_ = false, done_ = false;
  std::vector<double> point_;
  std::vector<std::pair<int, double>> near_;
  mutable Eigen::MatrixXd chance_scratch_;
  mutable Eigen::MatrixXd margin_scratch_;
  std::vector<Eigen::MatrixXd> run_margin_;  // Sigma along the walked run (noise margin)
  std::vector<Eigen::MatrixXd> margin_along_;  // Sigma[0..H] of the plan being closed (noise margin)
  decltype(LapOptions::step) expected_step_;  // the laps' recursion under execution.noise: expected
  std::vector<Eigen::MatrixXd> run_D_;  // D along the current steering run (closed_loop)
  // Options::convex_steering: per cell, its literals if its required set is convex (empty
  // when the option is off or does not apply).
  std::vector<std::optional<std::vector<internal::SteerLiteral>>> convex_cells_;
};

std::optional<Eigen::VectorXd> SearchCall::SampleMean(int cell) {
  const Eigen::VectorXd& lo = boxes_lower_[cell];
  const Eigen::VectorXd& hi = boxes_upper_[cell];
  if ((lo.array() > hi.array()).any()) return std::nullopt;
  Eigen::VectorXd m(n_);
  for (int attempt = 0; attempt < 100; ++attempt) {
    for (int j = 0; j < n_; ++j) m(j) = lo(j) + (hi(j) - lo(j)) * Uniform();
    if (HoldsMean(cell, m)) return m;
  }
  return std::nullopt;
}

int SearchCall::ChooseCell() {
  // Sample: cell k with probability proportional to 1 / (active vertices in k), over the
  // cells that have active vertices.
  double total = 0.0;
  for (int k = 0; k <= K_; ++k) {
    const int count = tree_.cells[k].active->size();
    if (count > 0) total += 1.0 / count;
  }
  double r = Uniform() * total;
  int last = 0;
  for (int k = 0; k <= K_; ++k) {
    const int count = tree_.cells[k].active->size();
    if (count == 0) continue;
    last = k;
    r -= 1.0 / count;
    if (r < 0.0) return k;
  }
  return last;
}

int SearchCall::BestNearest(int cell, const std::vector<double>& query) {
  const internal::PointIndex& index = *tree_.cells[cell].active;
  index.Within(query.data(), opt_.near_radius, &near_);
  int best = -1;
  for (const auto& [v, dist] : near_)
    if (best < 0 || tree_.vertices[v].cost < tree_.vertices[best].cost) best = v;
  if (best >= 0) return best;
  return index.Nearest(query.data(), nullptr);
}

void SearchCall::InsertActive(int v) {
  Vertex& vx = tree_.vertices[v];
  Embed(vx.belief, &point_);
  vx.active = true;
  vx.active_point = tree_.cells[vx.cell].active->Add(point_.data(), v);
}

void SearchCall::MakeInactive(int v) {
  Vertex& vx = tree_.vertices[v];
  if (!vx.active) return;
  tree_.cells[vx.cell].active->Remove(vx.active_point);
  vx.active = false;
  if (vx.children == 0) Prune(v);
}

void SearchCall::Prune(int v) {
  // Remove inactive leaves, and then their inactive parents that became leaves (SST).
  while (v > 0) {
    Vertex& vx = tree_.vertices[v];
    if (vx.active || vx.children > 0 || !vx.alive) return;
    vx.alive = false;
    vx.inputs.clear();
    vx.inputs.shrink_to_fit();
    --tree_.alive;
    const int parent = vx.parent;
    --tree_.vertices[parent].children;
    v = parent;
  }
}

// Drain (Littlefield et al. 2013, Algorithm "is_node_locally_the_best" and pruning): the new
// belief is kept iff it is the cheapest near its witness. Returns the vertex or -1.
int SearchCall::AddVertex(int parent, int cell, const Belief& b, const Eigen::MatrixXd& D,
                          const std::vector<Eigen::VectorXd>& inputs, const Eigen::MatrixXd* margin) {
  Cell& c = tree_.cells[cell];
  Embed(b, &point_);
  const int depth = tree_.vertices[parent].depth + static_cast<int>(inputs.size());
  const double cost = VertexCost(b, depth);
  double dist = kInfinity;
  int witness = c.witnesses->Nearest(point_.data(), &dist);
  if (witness < 0 || dist > opt_.drain_radius) {
    witness = static_cast<int>(c.representative.size());
    c.witnesses->Add(point_.data(), witness);
    c.representative.push_back(-1);
  }
  const int peer = c.representative[witness];
  if (peer >= 0 && tree_.vertices[peer].cost <= cost) {
    ++result_.drained;
    return -1;
  }
  Vertex vx;
  vx.parent = parent;
  vx.cell = cell;
  vx.depth = depth;
  vx.belief = b;
  vx.estimate = D;
  if (margin) vx.margin = *margin;
  vx.inputs = inputs;
  vx.cost = cost;
  const int v = static_cast<int>(tree_.vertices.size());
  tree_.vertices.push_back(std::move(vx));
  ++tree_.vertices[parent].children;
  ++tree_.alive;
  InsertActive(v);
  c.representative[witness] = v;
  if (peer >= 0) MakeInactive(peer);
  return v;
}

bool SearchCall::ConvexSteer(int vertex, int cell, const Eigen::VectorXd& target) {
  if (convex_cells_.empty() || cell >= K_ || !convex_cells_[cell + 1]) return false;
  const std::vector<internal::SteerLiteral>* stay = convex_cells_[cell] ? &*convex_cells_[cell] : nullptr;
  const Belief start = tree_.vertices[vertex].belief;  // copy: the vertex vector may grow
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(pb_.system.m());
  std::vector<Eigen::MatrixXd> covariances;  // under constant noise independent of the inputs
  Belief b = start;
  for (int T = 1; T <= opt_.convex_steering_steps && (T == 1 || stay); ++T) {
    dynamics_.Step(b, zero, &b);
    covariances.push_back(b.covariance);
    std::optional<std::vector<Eigen::VectorXd>> U =
        internal::SteerIntoConvexCell(pb_, start.mean, covariances, stay, *convex_cells_[cell + 1], target);
    if (!U) continue;
    // Look one cell ahead (when it is convex): enter the next cell in T steps with a state from
    // which the cell after it is reachable in T2 more (the walk stops on entering, at T).
    if (cell + 2 <= K_ && convex_cells_[cell + 2]) {
      std::vector<const std::vector<internal::SteerLiteral>*> at(T, stay);
      at[T - 1] = &*convex_cells_[cell + 1];
      std::vector<Eigen::MatrixXd> covs = covariances;
      Belief c = b;
      for (int T2 = 1; T2 <= opt_.convex_steering_steps; ++T2) {
        dynamics_.Step(c, zero, &c);
        covs.push_back(c.covariance);
        at.push_back(&*convex_cells_[cell + 2]);
        if (T2 > 1) at[at.size() - 2] = &*convex_cells_[cell + 1];
        std::optional<std::vector<Eigen::VectorXd>> U2 =
            internal::SteerThroughConvexCells(pb_, start.mean, covs, at, T, target);
        if (U2) {
          U = std::move(U2);
          break;
        }
      }
    }
    SteeringRun run;
    run.inputs = std::move(*U);
    run.beliefs.push_back(start);
    for (const Eigen::VectorXd& u : run.inputs) run.beliefs.push_back(dynamics_.Step(run.beliefs.back(), u));
    Walk(vertex, cell, run);
    return true;
  }
  return false;
}

// Propagate (Algorithm 3, lines 10-20) from `vertex` towards `target` in `target_cell`, then
// the walk that keeps the valid part: it stops at the first step that leaves the current cell
// (or the state bounds), and ends with a vertex at the first entry into the next cell.
void SearchCall::Expand(int vertex, int target_cell, Eigen::VectorXd target) {
  const Vertex& from = tree_.vertices[vertex];
  const int cell = from.cell;
  if (target_cell == cell + 1 && ConvexSteer(vertex, cell, target)) return;
  Eigen::VectorXd eq_state, eq_input;
  equilibria_.Nearest(target, &eq_state, &eq_input);
  if (Uniform() < opt_.equilibrium_target_probability && HoldsMean(target_cell, eq_state) &&
      pb_.state_bounds.Contains(eq_state) && pb_.input_bounds.Contains(eq_input)) {
    target = eq_state;
  }
  const int steps = std::uniform_int_distribution<int>(1, opt_.max_propagation_steps)(rng_);
  const Belief start = from.belief;  // copy: the vertex vector may grow below
  const Eigen::MatrixXd start_estimate = from.estimate;
  // Where the belief-LQR run would be the LQR run itself (constant noise, weight 0), walking
  // it a second time would only find its own vertex again; and since Walk() keeps nothing
  // after the first belief where it stops, the run ends there (same inputs, fewer steps).
  if (!opt_.belief_lqr || !steering_.BeliefLqrCanChangeRun(opt_.belief_lqr_weight +
                                                            opt_.belief_lqr_running_weight)) {
    // Under closed_loop the stop test carries D along the run (the beliefs come in order);
    // the walk reuses those D (run_D_[j] after step j, matrices kept from call to call).
    const bool closed = chance_.closed_loop();
    if (closed) {
      if (static_cast<int>(run_D_.size()) < steps + 1) run_D_.resize(steps + 1);
      run_D_[0] = start_estimate;
    }
    int j = 0;
    bool last_stops = false;
    const Eigen::MatrixXd* prev_S = &start.covariance;
    Eigen::MatrixXd prev_S_copy;
    const SteeringRun run = steering_.SteerLqr(start, target, eq_input, steps, [&](const Belief& b) {
      static const Eigen::MatrixXd kNone;
      if (!closed) return last_stops = WalkStopsAt(cell, b, kNone);
      chance_.EstimateStep(run_D_[j], *prev_S, b.covariance, &run_D_[j + 1]);
      ++j;
      prev_S_copy = b.covariance;  // b lives in the run's vector, which may move
      prev_S = &prev_S_copy;
      return WalkStopsAt(cell, b, run_D_[j]);
    });
    // Under mlo the walk's tests are exactly WalkStopsAt's: it need not repeat them.
    if (!done_) Walk(vertex, cell, run, closed ? &run_D_ : nullptr, !closed, last_stops);
    return;
  }
  // The belief-LQR pass linearizes about the whole nominal run.
  const SteeringRun nominal = steering_.SteerLqr(start, target, eq_input, steps);
  const SteeringRun informed = steering_.SteerBeliefLqr(
      start, target, eq_input, nominal, opt_.belief_lqr_weight, opt_.belief_lqr_max_shift,
      opt_.belief_lqr_running_weight, opt_.belief_lqr_iterations);
  if (opt_.keep_nominal_run && !done_) Walk(vertex, cell, nominal);
  // The first walk may have retired the vertex as a dead end (and pruned it, if a leaf).
  if (!done_ && tree_.vertices[vertex].alive) Walk(vertex, cell, informed);
}

// Walk() ends at this belief: out of the state bounds, in the next cell, or out of this one.
// With the noise margin a belief in the next cell on S + D ends the walk only where the margin
// certifies it too (Walk), which this test does not know: it stops there only without it.
bool SearchCall::WalkStopsAt(int cell, const Belief& b, const Eigen::MatrixXd& D) const {
  return !pb_.state_bounds.Contains(b.mean) ||
         (cell < K_ && !margin_.active() && HoldsChance(cell + 1, b, D)) || !HoldsChance(cell, b, D);
}

void SearchCall::Walk(int vertex, int cell, const SteeringRun& run,
                      std::vector<Eigen::MatrixXd>* known_D, bool stop_tested, bool last_stops) {
  const int steps = static_cast<int>(run.inputs.size());
  int last_valid = 0;
  int end_cell = cell;
  // WalkStopsAt was false at beliefs 1..steps-1: each is in the state bounds, in `cell` and
  // not in the next one, so the loop below would step over them; only the last is tested.
  const int first_tested = stop_tested ? std::max(1, last_stops ? steps : steps + 1) : 1;
  if (stop_tested) last_valid = first_tested - 1;
  // Under closed_loop: D along the run (D[j] from D[j-1], S[j-1], S[j]; given in *known_D
  // when the steering's stop test computed them already), the cells on S + D and the executed
  // input u[j-1] + F e, e ~ N(0, D[j-1]), with its back-off.
  const bool closed = chance_.closed_loop();
  std::vector<Eigen::MatrixXd> own_D;
  std::vector<Eigen::MatrixXd>& D = known_D ? *known_D : own_D;
  if (closed && !known_D) {
    D.resize(steps + 1);
    D[0] = tree_.vertices[vertex].estimate;
  }
  // The noise margin (closed_loop, state-dependent noise): Sigma along the run, and every
  // test on S + D also on Sigma.
  const bool margin = margin_.active();
  if (margin) {
    if (static_cast<int>(run_margin_.size()) < steps + 1) run_margin_.resize(steps + 1);
    run_margin_[0] = VertexMargin(vertex);
  }
  for (int j = first_tested; j <= steps; ++j) {
    const Belief& b = run.beliefs[j];
    if (closed) {
      if (!chance_.InputsHold(run.inputs[j - 1], D[j - 1])) break;
      if (!known_D) chance_.EstimateStep(D[j - 1], run.beliefs[j - 1].covariance, b.covariance, &D[j]);
    }
    if (margin) {
      if (!MarginInputsHold(run.inputs[j - 1], run_margin_[j - 1])) break;
      margin_.Step(run_margin_[j - 1], b.mean, &run_margin_[j]);
    }
    static const Eigen::MatrixXd kNone;
    const Eigen::MatrixXd& Dj = closed ? D[j] : kNone;
    if (!pb_.state_bounds.Contains(b.mean)) break;
    // With the margin, a belief where the contract's S + D certifies the next cell but the
    // margin does not is no visit yet: the run stays in this cell there (where it holds this
    // cell's requirements) and the plan's cells put the visit where the margin holds too.
    if (cell < K_ && HoldsChance(cell + 1, b, Dj) &&
        (!margin || MarginHolds(cell + 1, b.mean, run_margin_[j]))) {
      last_valid = j;
      end_cell = cell + 1;
      break;
    }
    if (!HoldsChance(cell, b, Dj)) break;
    if (margin && !MarginHolds(cell, b.mean, run_margin_[j])) break;
    last_valid = j;
  }
  ++result_.propagations;
  if (last_valid == 0) {
    ++result_.empty_propagations;
    // A dead end: the first step left the cell though it stayed in the state bounds. One
    // step moves the mean by A m + B u, and the input's share is small against the drift of a
    // moving belief (and the covariance step does not depend on the input under constant
    // noise), so other targets would leave the cell there too. The vertex stops drawing
    // samples (it stays in the tree for its children and its witness); not the cell's last.
    // (Under mlo only: under closed_loop an input back-off can end the walk as well.)
    if (opt_.retire_dead_ends && !chance_.closed_loop() && steps >= 1 &&
        pb_.state_bounds.Contains(run.beliefs[1].mean) && !Holds(cell, run.beliefs[1]) &&
        tree_.cells[cell].active->size() > 1) {
      ++result_.retired_vertices;
      MakeInactive(vertex);
    }
    return;
  }
  std::vector<Eigen::VectorXd> inputs(run.inputs.begin(), run.inputs.begin() + last_valid);
  const int v = AddVertex(vertex, end_cell, run.beliefs[last_valid],
                          closed ? D[last_valid] : Eigen::MatrixXd(), inputs,
                          margin ? &run_margin_[last_valid] : nullptr);
  if (v >= 0) result_.deepest_cell = std::max(result_.deepest_cell, end_cell);
  if (end_cell != K_) return;
  if (!path_.loop) {
    if (v < 0) return;
    Plan plan;
    Branch(v, &plan.inputs, &plan.cells);
    if (Accept(std::move(plan))) done_ = true;
    return;
  }
  if (v >= 0) {
    if (TryCloseLoop(v)) done_ = true;
    return;
  }
  // Drain dropped the belief, but it is in cell K: the loop may still close from it (Drain
  // judges beliefs for growing the tree, not for closing).
  std::vector<Eigen::VectorXd> branch_inputs;
  std::vector<int> branch_cells;
  Branch(vertex, &branch_inputs, &branch_cells);
  for (int j = 0; j < last_valid; ++j) {
    branch_inputs.push_back(inputs[j]);
    branch_cells.push_back(j + 1 == last_valid ? end_cell : cell);
  }
  if (TryCloseLoop(branch_inputs, branch_cells)) done_ = true;
}

void SearchCall::Branch(int v, std::vector<Eigen::VectorXd>* inputs,
                        std::vector<int>* cells) const {
  std::vector<int> chain;
  for (int w = v; w >= 0; w = tree_.vertices[w].parent) chain.push_back(w);
  std::reverse(chain.begin(), chain.end());
  inputs->clear();
  cells->assign(1, 0);
  for (size_t i = 1; i < chain.size(); ++i) {
    const Vertex& w = tree_.vertices[chain[i]];
    const int parent_cell = tree_.vertices[w.parent].cell;
    for (size_t s = 0; s < w.inputs.size(); ++s) {
      inputs->push_back(w.inputs[s]);
      cells->push_back(s + 1 == w.inputs.size() ? w.cell : parent_cell);
    }
  }
}

// Exact steering of the mean to `to` (minimum-norm inputs over n steps, or more when the
// input bounds demand it); every position but the last must satisfy R_cell and the state
// bounds. Appends the inputs and the beliefs after `from`.
bool SearchCall::SteerExactly(const Belief& from, const Eigen::VectorXd& to, int cell,
                              std::vector<Eigen::VectorXd>* inputs, std::vector<Belief>* beliefs) {
  const LinearSystem& s = pb_.system;
  if ((from.mean - to).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, to.cwiseAbs().maxCoeff()))
    return true;  // already there
  for (int steps = std::max(1, n_ / std::max(1, s.m())); steps <= opt_.max_closing_steps; ++steps) {
    std::optional<std::vector<Eigen::VectorXd>> U =
        MinimumNormSteering(s.A, s.B, from.mean, to, steps);
    if (!U) continue;
    bool admissible = true;
    for (const Eigen::VectorXd& u : *U)
      if (!steer_bounds_.Contains(u)) {
        admissible = false;
        break;
      }
    if (!admissible) continue;
    std::vector<Belief> run;
    Belief b = from;
    bool ok = true;
    for (int k = 0; k < steps && ok; ++k) {
      dynamics_.Step(b, (*U)[k], &b);
      if (!pb_.state_bounds.Contains(b.mean)) ok = false;
      if (k + 1 < steps && !Holds(cell, b)) ok = false;
      run.push_back(b);
    }
    if (!ok) return false;  // more steps take much the same route
    inputs->insert(inputs->end(), U->begin(), U->end());
    beliefs->insert(beliefs->end(), run.begin(), run.end());
    return true;
  }
  return false;
}

bool SearchCall::TryCloseLoop(int v) {
  std::vector<Eigen::VectorXd> inputs;
  std::vector<int> cells;
  Branch(v, &inputs, &cells);
  return TryCloseLoop(inputs, cells);
}

bool SearchCall::TryCloseLoop(const std::vector<Eigen::VectorXd>& inputs,
                              const std::vector<int>& cells) {
  ++result_.closing_attempts;
  const int L = *path_.loop;
  if (L == K_) return CloseOneCellLoop(inputs, cells);
  std::vector<Belief> beliefs = SimulatePlan(steering_.dynamics(), pb_.initial, inputs);
  std::vector<int> candidates;
  for (int p = 0; p < static_cast<int>(cells.size()); ++p)
    if (cells[p] == L) candidates.push_back(p);
  if (candidates.empty()) return false;
  // The first entry into cell L, then random others.
  std::vector<int> tried{candidates.front()};
  for (int t = 1; t < opt_.loop_start_candidates && t < static_cast<int>(candidates.size()); ++t) {
    tried.push_back(
        candidates[std::uniform_int_distribution<size_t>(0, candidates.size() - 1)(rng_)]);
  }
  for (int l : tried)
    if (CloseLoopTo(inputs, cells, beliefs, l)) return true;
  return false;
}

bool SearchCall::CloseLoopTo(const std::vector<Eigen::VectorXd>& branch_inputs,
                             const std::vector<int>& branch_cells,
                             const std::vector<Belief>& branch_beliefs, int l) {
  Plan plan;
  plan.inputs = branch_inputs;
  plan.cells = branch_cells;
  std::vector<Belief> beliefs = branch_beliefs;
  const size_t before = plan.inputs.size();
  if (!SteerExactly(beliefs.back(), branch_beliefs[l].mean, K_, &plan.inputs, &beliefs))
    return false;
  if (plan.inputs.size() == before) return false;  // a loop needs at least one step
  // Positions after the vertex are in cell K; the last one is position l of the next lap.
  for (size_t k = before + 1; k < plan.inputs.size(); ++k) plan.cells.push_back(K_);
  plan.cells.push_back(*path_.loop);
  plan.loop_start = l;
  if (!LapsHold(plan, beliefs)) return false;
  return Accept(std::move(plan));
}

// One-cell loop (L = K): steer exactly to an equilibrium in cell K, hover there with its input
// until the covariance settles, and loop on the last hover step.
bool SearchCall::CloseOneCellLoop(const std::vector<Eigen::VectorXd>& inputs,
                                  const std::vector<int>& cells) {
  const std::vector<Belief> beliefs0 = SimulatePlan(steering_.dynamics(), pb_.initial, inputs);
  // Candidate equilibria: the nearest one, then sampled ones of cell K; tried in order of
  // their robustness (how far the required set is from failing) at the vertex's covariance,
  // so that hovering, as the covariance settles, has room.
  struct Candidate {
    Eigen::VectorXd state, input;
    double robustness;
  };
  std::vector<Candidate> candidates;
  for (int c = 0; c < 1 + kSampledEquilibria; ++c) {
    Eigen::VectorXd aim = beliefs0.back().mean;
    if (c > 0) {
      std::optional<Eigen::VectorXd> sample = SampleMean(K_);
      if (!sample) continue;
      aim = *sample;
    }
    Candidate cand;
    equilibria_.Nearest(aim, &cand.state, &cand.input);
    if (!HoldsMean(K_, cand.state) || !pb_.state_bounds.Contains(cand.state) ||
        !pb_.input_bounds.Contains(cand.input))
      continue;
    cand.robustness = Robustness(K_, Belief{cand.state, beliefs0.back().covariance});
    candidates.push_back(std::move(cand));
  }
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.robustness > b.robustness; });
  if (static_cast<int>(candidates.size()) > kTriedEquilibria) candidates.resize(kTriedEquilibria);
  for (const Candidate& cand : candidates) {
    const Eigen::VectorXd& x_eq = cand.state;
    const Eigen::VectorXd& u_eq = cand.input;
    Plan plan;
    plan.inputs = inputs;
    plan.cells = cells;
    std::vector<Belief> beliefs = beliefs0;
    const size_t before = plan.inputs.size();
    if (!SteerExactly(beliefs.back(), x_eq, K_, &plan.inputs, &beliefs)) continue;
    if (plan.inputs.size() > before && !Holds(K_, beliefs.back())) continue;
    // Hover: the mean stays at x_eq (A x_eq + B u_eq = x_eq); the covariance follows the
    // Riccati recursion towards its fixed point.
    bool ok = true;
    int hovered = 0;
    while (true) {
      Belief next;
      dynamics_.Step(beliefs.back(), u_eq, &next);
      plan.inputs.push_back(u_eq);
      const double change = ScaledChange(next.covariance, beliefs.back().covariance);  // scale-free
      beliefs.push_back(std::move(next));
      ++hovered;
      if (!Holds(K_, beliefs.back()) || !pb_.state_bounds.Contains(beliefs.back().mean)) {
        ok = false;
        break;
      }
      if (change <= 1e-10 ||
          hovered >= std::max(1, opt_.max_hover_steps))
        break;
    }
    if (!ok) continue;
    plan.cells.resize(plan.inputs.size() + 1, K_);
    plan.loop_start = static_cast<int>(plan.inputs.size()) - 1;
    if (!LapsHold(plan, beliefs)) continue;
    if (Accept(std::move(plan))) return true;
  }
  return false;
}

// Under closed_loop, the positions 0..H-1 of a closed plan on S + D and the executed inputs
// with their back-off (the walk checked the tree's part; the closing steps are checked here).
bool SearchCall::ClosedLoopPrefixHolds(const Plan& plan, const std::vector<Belief>& beliefs,
                                       std::vector<Eigen::MatrixXd>* estimates) {
  *estimates = chance_.EstimateCovariances(beliefs);
  const int H = plan.steps();
  for (int k = 0; k < H; ++k) {
    if (!chance_.InputsHold(plan.inputs[k], (*estimates)[k])) return false;
    if (!HoldsChance(plan.cells[k], beliefs[k], (*estimates)[k])) return false;
  }
  if (!margin_.active()) return true;
  margin_along_ = margin_.Along(beliefs);  // continued by LapsHold's laps
  for (int k = 0; k < H; ++k) {
    if (!MarginInputsHold(plan.inputs[k], margin_along_[k])) return false;
    if (!MarginHolds(plan.cells[k], beliefs[k].mean, margin_along_[k])) return false;
  }
  return true;
}

const Eigen::MatrixXd& SearchCall::VertexMargin(int v) {
  Vertex& vx = tree_.vertices[v];
  if (vx.margin.size() == 0) {
    if (vx.parent < 0) {
      vx.margin = margin_.Initial(vx.belief.covariance);
    } else {  // a vertex grown without the margin (not in one search's tree): along its branch
      Plan plan;
      Branch(v, &plan.inputs, &plan.cells);
      vx.margin = margin_.Along(SimulatePlan(dynamics_, pb_.initial, plan.inputs)).back();
    }
  }
  return tree_.vertices[v].margin;
}

// The covariance condition over the infinite run, with the verifier's unrolling (UnrollLaps,
// control.h): lap after lap (the means are periodic, positions l..H-1) every position must
// satisfy its cell's required set on the chance covariance (and under closed_loop the executed
// inputs their back-off), until S (and D) converge, or with the lap rule when S[H] <= S[l];
// where the rule's laps fail, the exact laps decide, as in the verifier.
bool SearchCall::LapsHold(const Plan& plan, const std::vector<Belief>& beliefs) {
  const int l = *plan.loop_start;
  // Under mlo the first lap's positions were checked while the branch and the loop were
  // built: with S[H] <= S[l] the later laps are no less certain.
  if (!chance_.closed_loop() && LapStartsNoLessCertain(beliefs[l].covariance, beliefs.back().covariance))
    return true;
  std::vector<Eigen::MatrixXd> estimates;
  if (chance_.closed_loop() && !ClosedLoopPrefixHolds(plan, beliefs, &estimates)) return false;
  auto stop = [&] { return OutOfTime(); };
  if (chance_.expected_noise()) {
    // execution.noise: expected: the verifier's laps, on (S~, D~) of the expected noise, exact
    // until both converge (no lap rule).
    // Sigma along the plan: ClosedLoopPrefixHolds' (the margin is always active here).
    ExpectedNoiseCovariances split = margin_.Split(margin_along_);
    std::vector<Belief> expected(beliefs);
    for (size_t k = 0; k < expected.size(); ++k) expected[k].covariance = std::move(split.S[k]);
    if (!expected_step_) expected_step_ = ExpectedNoiseLapStep(pb_);
    LapOptions lo;
    lo.max_laps = opt_.max_laps;
    lo.step = expected_step_;
    auto visit = [&](const LapPosition& at) {
      if (at.lap >= 2 && !chance_.InputsHold(plan.inputs[at.step], *at.estimate)) return false;
      return margin_tests_[plan.cells[at.step]].Holds(*at.mean, *at.chance);
    };
    return UnrollLaps(chance_, dynamics_, expected, split.D, l, lo, visit, stop).complete();
  }
  // The noise margin continues lap after lap from Sigma[H] (the start of lap 2).
  Eigen::MatrixXd sigma;
  auto visit = [&](const LapPosition& at) {
    if (at.lap >= 2 && chance_.closed_loop() &&
        !chance_.InputsHold(plan.inputs[at.step], *at.estimate))
      return false;
    if (margin_.active()) {
      if (at.lap >= 2) {
        if (at.lap == 2 && at.step == l) sigma = margin_along_.back();
        else margin_.Step(sigma, *at.mean, &sigma);
        if (!MarginInputsHold(plan.inputs[at.step], sigma) || !MarginHolds(plan.cells[at.step], *at.mean, sigma))
          return false;
      }
    }
    return HoldsChance(plan.cells[at.step], *at.mean, *at.chance);
  };
  LapOptions lo;
  lo.max_laps = opt_.max_laps;
  LapUnrolling u = UnrollLaps(chance_, dynamics_, beliefs, estimates, l, lo, visit, stop);
  if (u.complete()) return true;
  if (OutOfTime() || !LapStartsNoLessCertain(beliefs[l].covariance, beliefs.back().covariance))
    return false;  // no lap rule was used: these were the exact laps
  lo.use_lap_rule = false;
  return UnrollLaps(chance_, dynamics_, beliefs, estimates, l, lo, visit, stop).complete();
}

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
    for (int j = 0; j < n_; ++j) query[j] = (*target)(j);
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

}  // namespace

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
      if (j > shared) {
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
  if (tree->vertices.empty()) {
    // A fresh tree: the root is the initial belief in cell 0, the first witness of cell 0.
    Vertex root;
    root.belief = problem.initial;
    if (problem.execution.closed_loop())  // D[0] = 0: position 0 is labelled on S0
      root.estimate = Eigen::MatrixXd::Zero(problem.system.n(), problem.system.n());
    root.cost = VertexCost(root.belief, 0);
    root.active = true;
    std::vector<double> p;
    Embed(root.belief, &p);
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
    const SteeringEntry& steering =
        Steering(LqrWeights{options.lqr_state_weight, options.lqr_input_weight});
    SearchCall call(problem, dynamics, equilibria, projector, steering.bounds, *steering.steering,
                    path, options, stop, tree.get(), &result);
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
      SearchCall again(problem, dynamics, equilibria, projector, steering.bounds, *steering.steering,
                       path, plain, stop, tree.get(), &result);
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
