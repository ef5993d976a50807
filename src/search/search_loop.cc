// The feasibility search's loop closing: exact (minimum-norm) closing segments back to a
// position of cell L, the one-cell loop by hovering at an equilibrium, and the covariance
// checks over the laps (the closed-loop prefix and UnrollLaps).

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

// One-cell loop closing: equilibria sampled per attempt, and how many of the best are tried.
constexpr int kSampledEquilibria = 8;
constexpr int kTriedEquilibria = 3;

// Exact steering of the mean to `to` (minimum-norm inputs over n steps, or more when the
// input bounds demand it); every position but the last must satisfy R_cell and the state
// bounds. Appends the inputs and the beliefs after `from`.
bool SearchCall::SteerExactly(const Belief& from, const Eigen::VectorXd& to, int cell,
                              std::vector<Eigen::VectorXd>* inputs, std::vector<Belief>* beliefs) {
  const LinearSystem& s = pb_.system;
  if ((from.mean - to).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, to.cwiseAbs().maxCoeff()))
    return true;  // already there
  for (int steps = std::max(1, n_ / std::max(1, s.m())); steps <= opt_.max_closing_steps; ++steps) {
    if (!gramian_steering_) gramian_steering_.emplace(s.A, s.B);
    std::optional<std::vector<Eigen::VectorXd>> U = gramian_steering_->Steer(from.mean, to, steps);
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

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
