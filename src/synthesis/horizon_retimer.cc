#include "synthesis/horizon_retimer.h"

#include <algorithm>
#include <vector>

#include "trajopt/timed_unrolling.h"

namespace idprtl::internal {
namespace {

// Shapes of the whole-horizon MILP longer than this are not tried.
constexpr int kMaxSteps = kMaxHorizonMilpSteps;
// The proof: every row loosened by this (relative), and at most this many plan lengths.
constexpr double kProofRelaxation = 1e-6;
constexpr int kMaxProofLengths = 64;

std::string ShapeText(const PlanShape& s) {
  return std::to_string(s.first) + " steps, " + (s.second ? "loop from " + std::to_string(*s.second) : "no loop");
}

}  // namespace

HorizonRetimer::HorizonRetimer(const Problem& given, const Synthesizer::Options& options, bool timed,
                               Clock::time_point start, Synthesizer::Statistics* stats, const Progress* progress)
    : given_(given), options_(options), timed_(timed), start_(start), st_(*stats), progress_(progress) {
  const std::optional<long long> h = timed ? FormulaHorizon(given.formula) : std::nullopt;
  bounded_ = h.has_value();
  retime_budget_ = std::max(1.0, (bounded_ ? 0.4 : 0.1) * options.time_limit);
  // Constant noise: the back-offs do not depend on the plan, so the MILP at the horizon is
  // exact for every plan with a loop or at least h steps (their first h + 1 positions).
  if (bounded_ && !given.system.noise.state_dependent() && *h <= kMaxSteps)
    deciding_shape_ = PlanShape{static_cast<int>(std::max<long long>(1, *h)), std::nullopt};
}

ConvexStage::Result HorizonRetimer::Run(const PlanShape& shape, ConvexStage::Options co, const std::string& what,
                                        const std::string& path) {
  if (!stage_) stage_ = std::make_unique<ConvexStage>(given_);
  co.milp_solver = options_.milp_solver;
  const Clock::time_point t0 = Clock::now();
  ConvexStage::Result r = stage_->SolveHorizon(shape.first, shape.second, co, options_.stop);
  st_.convex_seconds += Since(t0);
  seconds_ += Since(t0);
  ++st_.horizon_milps;
  st_.convex_lp_solves += r.lp_solves;
  st_.convex_milp_solves += r.milp_solves;
  if (r.milp_solves > 0) st_.convex_program = "milp";
  Synthesizer::Iteration it;
  it.index = ++index_;
  it.path = what + ": " + path;
  it.success = r.success();
  it.outcome = r.success() ? "feasible (" + what + ", " + std::to_string(r.seconds) + " s)"
                           : what + " " + ToString(r.status) + ": " + r.message;
  it.elapsed = Since(start_);
  if (*progress_) (*progress_)(it);
  last_ = it.path + ": " + it.outcome;
  return r;
}

bool HorizonRetimer::TryShape(const PlanShape& shape, double budget) {
  if (!(timed_ || options_.horizon_milp_only) || !options_.convex_stage || Remaining() <= 0) return false;
  const auto before = tried_.find(shape);
  if (before != tried_.end()) {
    if (!before->second.second) return false;  // decided (or failed) at this shape
    budget = std::max(budget, 2 * before->second.first);
  }
  // At most about half of the solve: the MILP's share never exceeds the rest's (at least
  // retime_budget), so the untimed layers keep proposing plans of other shapes.
  if (!options_.horizon_milp_only) budget = std::min(budget, std::max(retime_budget_, Since(start_) - 2 * seconds_));
  ConvexStage::Options co;
  co.time_budget = std::max(1e-3, std::min(Remaining(), budget));
  ConvexStage::Result r = Run(shape, co, "horizon MILP", ShapeText(shape));
  tried_[shape] = {co.time_budget, r.status == ConvexStage::Status::kTimeout};
  if (r.status == ConvexStage::Status::kInfeasible && deciding_shape_ && shape == *deciding_shape_ &&
      !options_.horizon_milp_only && Prove())
    return true;
  if (!r.success()) return false;
  found_ = std::move(r);
  return true;
}

bool HorizonRetimer::Turn(bool through_shapes) {
  if (!timed_ || !options_.convex_stage || seconds_ >= 0.5 * Since(start_)) return false;
  // One retiming's budget for the shortest open shape; with `through_shapes`, for the open
  // shapes in order, each at most once, so that a shape the MILP decides at once (a bounded
  // formula's short shapes are often infeasible in milliseconds) leaves the rest of the turn
  // to the next.
  const double end = Since(start_) + retime_budget_;
  std::vector<PlanShape> open;
  if (bounded_)
    for (const PlanShape& s : FirstHorizonShapes(given_.formula, kMaxSteps))
      if (!tried_.count(s)) open.push_back(s);
  for (const auto& [shape, last] : tried_)
    if (last.second) open.push_back(shape);
  std::sort(open.begin(), open.end());
  for (const PlanShape& shape : open) {
    if (TryShape(shape, end - Since(start_))) return true;
    if (!through_shapes || Since(start_) >= end || Stopped() || Remaining() <= 0) return false;
  }
  return false;
}

bool HorizonRetimer::Retime(const std::optional<Plan>& plan) {
  if (!plan || !timed_) return false;
  if (Repair(*plan, Since(start_) + 0.25 * retime_budget_)) return true;
  const double end = Since(start_) + retime_budget_;
  for (const PlanShape& shape : RetimeShapes(given_.formula, {plan->steps(), plan->loop_start}, kMaxSteps)) {
    if (Since(start_) >= end || Stopped()) break;
    if (TryShape(shape, end - Since(start_))) return true;
  }
  return false;
}

// The MILP at the deciding shape (a bounded formula's horizon, else the plan's own) keeping
// the plan's literals before its last w steps, w = 8, 16, 32 (Options::horizon_reference): the
// untimed layers found the order of the cells, and the restricted MILP retimes the end, where
// a missed deadline or a window left too soon usually lies. Failures decide nothing.
bool HorizonRetimer::Repair(const Plan& plan, double end) {
  if (!options_.convex_stage) return false;
  PlanShape shape{plan.steps(), plan.loop_start};
  if (bounded_) shape = {static_cast<int>(std::clamp<long long>(*FormulaHorizon(given_.formula), 1, kMaxSteps)), std::nullopt};
  if (shape.first > kMaxSteps) return false;
  for (int w : {8, 16, 32}) {
    const int keep = plan.steps() - w;
    if (keep <= 0 || Since(start_) >= end || Stopped() || Remaining() <= 0) break;
    ConvexStage::Options co;
    co.time_budget = std::max(1e-3, std::min(Remaining(), end - Since(start_)));
    co.horizon_reference = &plan;
    co.horizon_keep_until = keep;
    ConvexStage::Result r = Run(shape, co, "horizon MILP repair",
                                ShapeText(shape) + ", the missed plan kept before position " + std::to_string(keep));
    if (r.success()) {
      found_ = std::move(r);
      return true;
    }
  }
  return false;
}

// The MILP at the horizon h decides every plan with a loop or at least h steps; a plan without
// loop of fewer steps is not one of its points (past its end nothing holds, and its last state
// may not extend within the bounds), so every shorter length from FormulaMinPositions - 1 is
// solved too. All infeasible with every row loosened by kProofRelaxation: the proof.
bool HorizonRetimer::Prove() {
  const int h = deciding_shape_->first;
  const long long need = FormulaMinPositions(given_.formula);
  const int first = static_cast<int>(std::clamp<long long>(need - 1, 1, h));
  if (h - first + 1 > kMaxProofLengths) return false;
  std::vector<int> lengths{h};
  for (int len = first; len < h; ++len) lengths.push_back(len);
  for (int len : lengths) {
    if (Remaining() <= 0 || Stopped()) return false;
    ConvexStage::Options co;
    co.time_budget = std::max(1e-3, Remaining());
    co.horizon_relaxation = kProofRelaxation;
    const ConvexStage::Result r = Run({len, std::nullopt}, co, "horizon MILP proof", std::to_string(len) + " steps, no loop, rows loosened");
    if (r.status != ConvexStage::Status::kInfeasible) return false;
  }
  proved_ = true;
  proof_detail_ = "the bounded formula looks at positions 0.." + std::to_string(h) + "; its MILP is infeasible at " +
                  std::to_string(h) + " steps (every plan with a loop or at least that many steps)" +
                  (first < h ? " and at every length from " + std::to_string(first) + " steps (" +
                                   std::to_string(h - first) + " lengths, the shortest that can satisfy it)"
                             : std::string(" (no shorter plan can satisfy it)")) +
                  ", with every row loosened by " + std::to_string(kProofRelaxation) + " (1 + |rhs|)";
  return true;
}

}  // namespace idprtl::internal
