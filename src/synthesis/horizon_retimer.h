#pragma once
// The whole-horizon MILP's part of a solve (private to the synthesizer; docs/time_bounds.md,
// "Exact timing" and "A proof from the horizon MILP"): plans of the untimed over-approximation
// that missed a time bound are repaired and retimed by ConvexStage::SolveHorizon on the exact
// timed formula, the MILP gets turns of its own between iterations, and a bounded formula
// under constant noise whose MILP is infeasible at every plan length is proved infeasible.

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "idprtl/synthesis.h"
#include "idprtl/trajopt.h"
#include "synthesis/horizon_shapes.h"

namespace idprtl::internal {

class HorizonRetimer {
 public:
  using Clock = std::chrono::steady_clock;
  using Progress = std::function<void(const Synthesizer::Iteration&)>;

  /// `given`: the problem with its timed formula; `timed`: whether it has time bounds. The
  /// options (read at each call: their stop flag), statistics and progress outlive this.
  HorizonRetimer(const Problem& given, const Synthesizer::Options& options, bool timed, Clock::time_point start,
                 Synthesizer::Statistics* stats, const Progress* progress);

  /// Every operator has a finite upper bound (FormulaHorizon).
  bool bounded_formula() const { return bounded_; }
  /// One retiming's budget: 40% of the time limit for a bounded formula (the MILP's own
  /// ground: its horizon decides it), 10% otherwise, at least 1 s.
  double retime_budget() const { return retime_budget_; }

  /// The MILP at one shape, with `budget` seconds (twice the last one for a shape that ran out
  /// of time; a shape decided or failed before is not tried again). True iff it found a
  /// verified plan (found()) or, at a bounded formula's deciding shape, the proof (proved()).
  bool TryShape(const PlanShape& shape, double budget);
  /// The MILP's own turn between iterations: while it has had less than half the time so far,
  /// one retiming's budget for the shortest shape still open (a bounded formula's ladder, a
  /// shape that ran out of time); with `through_shapes`, for the open shapes in order, each
  /// at most once (the synthesizer asks for it after a convex stage ran out of time).
  bool Turn(bool through_shapes = false);
  /// A plan of the untimed over-approximation that missed a time bound: repaired first (the
  /// MILP keeping its literals but for its last 8, 16, 32 steps, a quarter of the budget),
  /// then the shapes RetimeShapes gives for it.
  bool Retime(const std::optional<Plan>& plan);

  bool proved() const { return proved_; }
  const std::string& proof_detail() const { return proof_detail_; }
  /// The verified plan of the last true answer without proof.
  const ConvexStage::Result& found() const { return *found_; }
  /// The last try's shape and outcome, in words.
  const std::string& last() const { return last_; }

 private:
  double Since(Clock::time_point t) const { return std::chrono::duration<double>(Clock::now() - t).count(); }
  double Remaining() const { return options_.time_limit - Since(start_); }
  bool Stopped() const { return options_.stop && options_.stop->load(); }
  // One SolveHorizon call with the solve's bookkeeping: the statistics, a progress line
  // (`what` names the kind of try, `path` the shape), last().
  ConvexStage::Result Run(const PlanShape& shape, ConvexStage::Options co, const std::string& what,
                          const std::string& path);
  bool Repair(const Plan& plan, double end);
  bool Prove();

  const Problem& given_;
  const Synthesizer::Options& options_;
  const bool timed_;
  const Clock::time_point start_;
  Synthesizer::Statistics& st_;
  const Progress* progress_;
  bool bounded_ = false;
  double retime_budget_ = 1.0;
  // A bounded formula under constant noise: the MILP at its horizon without loop, whose
  // infeasibility starts the proof.
  std::optional<PlanShape> deciding_shape_;
  std::unique_ptr<ConvexStage> stage_;
  // Per shape: the budget of its last try, and whether it ran out of time (only then is the
  // shape tried again, with twice the budget).
  std::map<PlanShape, std::pair<double, bool>> tried_;
  std::optional<ConvexStage::Result> found_;
  int index_ = 0;
  double seconds_ = 0.0;
  std::string last_;
  bool proved_ = false;
  std::string proof_detail_;
};

}  // namespace idprtl::internal
