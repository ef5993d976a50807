// The feasibility search's propagation (paper Algorithm 3, lines 10-20): the steering calls
// (LQR, the convex one-LP steering) from a vertex towards a target, and the walk
// that keeps the valid part of a run as a new vertex.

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
namespace internal {
namespace fsearch {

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
        internal::SteerIntoConvexCell(pb_, start.mean, covariances, stay, *convex_cells_[cell + 1], target,
                                      units_.state_factor, units_.input_factor);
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
            internal::SteerThroughConvexCells(pb_, start.mean, covs, at, T, target, units_.state_factor,
                                              units_.input_factor);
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
  // Walk() keeps nothing after the first belief where it stops, so the run ends there (same
  // inputs, fewer steps).
  {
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
  }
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
  unsigned met = tree_.vertices[vertex].deadline_met;
  if (prune_) {
    const int depth = tree_.vertices[vertex].depth;
    for (int j = 1; j <= last_valid; ++j) met |= prune_->Met(run.beliefs[j].mean, depth + j);
  }
  const int v = AddVertex(vertex, end_cell, run.beliefs[last_valid],
                          closed ? D[last_valid] : Eigen::MatrixXd(), inputs,
                          margin ? &run_margin_[last_valid] : nullptr, met);
  if (v == kDeadlinePruned) return;  // no completion of this branch meets the deadlines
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

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
