#pragma once
// The deterministic tasks as OMPL problems: the discrete-time linear dynamics as a
// StatePropagator (one propagation step = one step of the spec), validity = inside the state
// box and outside the avoid boxes, and two planners:
//   - SST (ompl::control::SST) towards the single target box, a sampleable goal region;
//   - LTLPlanner (ompl::control::LTLPlanner) for the co-safe sequence F(a & F(b & F c)) with
//     the safety automaton G !obstacle, over a grid PropositionalDecomposition of the boxes.

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "deterministic_task.h"

namespace idprtl::peers {

struct OmplSettings {
  /// Control durations are sampled in [min_steps, max_steps] whole steps of the spec.
  unsigned int min_steps = 1;
  unsigned int max_steps = 10;
  /// SST's radii in the state space metric (OMPL's defaults: 0.2 and 0.1).
  double sst_selection_radius = 0.2;
  double sst_pruning_radius = 0.1;
  /// SST's goal bias (OMPL's default 0.05).
  double sst_goal_bias = 0.05;
};

struct OmplRun {
  bool solved = false;   // an exact solution (not an approximate one)
  double seconds = 0.0;  // wall clock of setup + solve, up to the first exact solution
  std::string planner;   // "SST" or "LTLPlanner"
  std::string message;   // PlannerStatus as text, and details
  /// The solution expanded to one input per discrete step, and the states OMPL reports at
  /// the end of each of its controls (for the re-simulation check).
  std::vector<Eigen::VectorXd> inputs;
  std::vector<ReportedState> reported;
  /// Grid of the propositional decomposition (LTLPlanner only): cells per dimension.
  int grid_cells = 0;
};

/// SST from task.start to the (single) target box; validity excludes the avoid boxes at every
/// step. Seeds OMPL's seed generator with `seed` (> 0) first. Stops at the first exact solution.
OmplRun RunSst(const DeterministicTask& task, std::uint32_t seed, double time_limit,
               const OmplSettings& settings = {});

/// LTLPlanner for "visit task.sequence in order" (SequenceAutomaton) and "never enter an
/// avoid box" (AvoidanceAutomaton); the obstacles are also excluded by the validity checker.
/// The grid is the coarsest one (at least 10 cells per dimension) whose cell edges contain all
/// box edges, so every cell lies entirely inside or outside each box. Throws
/// std::invalid_argument if no grid up to 200 cells per dimension aligns.
OmplRun RunLtl(const DeterministicTask& task, std::uint32_t seed, double time_limit,
               const OmplSettings& settings = {});

}  // namespace idprtl::peers
