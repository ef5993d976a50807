// Internal to the feasibility search: SearchCall, everything one call of
// FeasibilitySearch::Search works with. Its members are defined by idea: the tree and
// nearest-neighbour bookkeeping (search_tree.cc), propagation (search_propagate.cc), loop
// closing (search_loop.cc), the noise-margin hooks (search_margin.cc), and the iteration loop
// with the last gate (feasibility_search.cc).

#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <utility>
#include <vector>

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
#include "search/gramian_steering.h"
#include "search/deadline_prune.h"
#include "search/search_tree.h"
#include "search/search_units.h"

namespace idprtl {
namespace internal {
namespace fsearch {

// Everything one call of Search works with.
class SearchCall {
 public:
  SearchCall(const Problem& problem, const BeliefDynamics& dynamics,
             const EquilibriumSet& equilibria, const InputProjector& projector,
             const InputBounds& steer_bounds, const BeliefSteering& steering,
             const internal::SearchUnits& units, const AbstractPath& path, const FeasibilitySearch::Options& options,
             const std::atomic<bool>* stop, Tree* tree, FeasibilitySearch::Result* result,
             const DeadlinePrune* prune = nullptr)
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
        units_(units),
        rng_(options.seed),
        n_(problem.system.n()),
        K_(path.size() - 1),
        start_(Clock::now()),
        prune_(prune && !prune->empty() ? prune : nullptr) {
    // Sampling boxes of the cells: the state bounds cut by the axis-aligned literals that the
    // required sets force; infinite bounds are replaced by a window around the initial mean,
    // of the state's range (search_units.h: it scales with the state's units).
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
        const double window = 2.0 * units_.state_range(j);
        if (!std::isfinite(lo(j))) lo(j) = std::min(m0, hi(j)) - window;
        if (!std::isfinite(hi(j))) hi(j) = std::max(m0, lo(j)) + window;
      }
      boxes_lower_[k] = lo;
      boxes_upper_[k] = hi;
    }
    if (opt_.information_share > 0.0 && pb_.system.noise.state_dependent()) {
      // Information-guided sampling (Options::information_share): its own copy of W(x)
      // (a NoiseModel must not be shared between threads) and C S C'.
      info_noise_ = std::make_unique<NoiseModel>(pb_.system.noise);
      const Eigen::MatrixXd S = pb_.initial.covariance + pb_.system.disturbance;
      info_gram_ = pb_.system.C * S * pb_.system.C.transpose();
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
      case NodeKind::kLiteral:  // in the search's units (SearchUnits::atom_length)
        return LiteralMargin(pb_.atoms[f.literal.atom], f.literal.negated, b.mean, b.covariance) /
               units_.atom_length[f.literal.atom];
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
  // Returns the new vertex, -1 when Drain drops it, kDeadlinePruned when it can no longer meet
  // a deadline (`met`: DeadlinePrune's bits along its branch).
  static constexpr int kDeadlinePruned = -2;
  int AddVertex(int parent, int cell, const Belief& b, const Eigen::MatrixXd& D,
                const std::vector<Eigen::VectorXd>& inputs, const Eigen::MatrixXd* margin = nullptr,
                unsigned met = 0);
  // The noise margin (noise_margin.h): R_cell on Sigma's true-state block, and the executed
  // input's back-off on its filter-mean block; true when the margin is inactive.
  bool MarginHolds(int cell, const Eigen::VectorXd& mean, const Eigen::MatrixXd& Sigma) const;
  bool MarginInputsHold(const Eigen::VectorXd& u, const Eigen::MatrixXd& Sigma) const;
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
  const internal::SearchUnits& units_;
  std::mt19937_64 rng_;
  const int n_;
  const int K_;
  const Clock::time_point start_;
  const DeadlinePrune* prune_;  // null: no deadlines
  std::vector<Eigen::VectorXd> boxes_lower_, boxes_upper_;
  // Information-guided sampling (search_tree.cc, SampleMean): W(x) and C S C'.
  std::unique_ptr<NoiseModel> info_noise_;
  Eigen::MatrixXd info_gram_, info_w_;
  double Information(const Eigen::VectorXd& m);
  std::optional<internal::GramianSteering> gramian_steering_;  // SteerExactly's, built on first use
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

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
