#include "ompl_planners.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/planners/ltl/Automaton.h>
#include <ompl/control/planners/ltl/LTLPlanner.h>
#include <ompl/control/planners/ltl/LTLProblemDefinition.h>
#include <ompl/control/planners/ltl/LTLSpaceInformation.h>
#include <ompl/control/planners/ltl/ProductGraph.h>
#include <ompl/control/planners/ltl/PropositionalDecomposition.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/planners/syclop/GridDecomposition.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace idprtl::peers {
namespace {

namespace ob = ompl::base;
namespace oc = ompl::control;
using Clock = std::chrono::steady_clock;
using RealState = ob::RealVectorStateSpace::StateType;
using RealControl = oc::RealVectorControlSpace::ControlType;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Eigen::VectorXd StateVector(const ob::State* state, int n) {
  const double* values = state->as<RealState>()->values;
  return Eigen::Map<const Eigen::VectorXd>(values, n);
}

Eigen::VectorXd ControlVector(const oc::Control* control, int m) {
  const double* values = control->as<RealControl>()->values;
  return Eigen::Map<const Eigen::VectorXd>(values, m);
}

/// Whole steps in `duration` seconds of the spec's step `dt`; throws unless whole.
unsigned int WholeSteps(double duration, double dt) {
  const double steps = duration / dt;
  const long rounded = std::lround(steps);
  if (rounded < 0 || std::abs(steps - static_cast<double>(rounded)) > 1e-9 * std::max(1.0, steps))
    throw ompl::Exception("control duration " + std::to_string(duration) +
                          " is not a whole number of steps of " + std::to_string(dt));
  return static_cast<unsigned int>(rounded);
}

/// x[k+1] = A x[k] + B u[k], applied once per step of the spec: a discrete-time system,
/// so there is nothing to integrate and no step is ever split.
class LinearStepPropagator : public oc::StatePropagator {
 public:
  LinearStepPropagator(const oc::SpaceInformationPtr& si, const DeterministicTask& task)
      : oc::StatePropagator(si), task_(task) {}

  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override {
    Eigen::VectorXd x = StateVector(state, task_.n());  // copied first: state may be result
    const Eigen::VectorXd u = ControlVector(control, task_.m());
    for (unsigned int k = WholeSteps(duration, task_.dt); k > 0; --k) x = task_.Step(x, u);
    Eigen::Map<Eigen::VectorXd>(result->as<RealState>()->values, task_.n()) = x;
  }

  bool canPropagateBackward() const override { return false; }

 private:
  const DeterministicTask& task_;
};

/// The target box as a goal region; sampled uniformly (box clipped to the state bounds on
/// its constrained states, the other states uniform in their bounds).
class BoxGoal : public ob::GoalSampleableRegion {
 public:
  BoxGoal(const ob::SpaceInformationPtr& si, const DeterministicTask& task, const Box& box)
      : ob::GoalSampleableRegion(si), task_(task), box_(box), sampler_(si->allocStateSampler()) {
    setThreshold(0.0);
  }

  /// Euclidean distance of the state to the box over its constrained states.
  double distanceGoal(const ob::State* state) const override {
    const Eigen::VectorXd x = StateVector(state, task_.n());
    double squared = 0.0;
    for (int i : box_.ConstrainedStates()) {
      const double gap = std::max({box_.lower[i] - x[i], x[i] - box_.upper[i], 0.0});
      squared += gap * gap;
    }
    return std::sqrt(squared);
  }

  bool isSatisfied(const ob::State* state) const override {
    return box_.StrictlyContains(StateVector(state, task_.n()));
  }

  bool isSatisfied(const ob::State* state, double* distance) const override {
    if (distance != nullptr) *distance = distanceGoal(state);
    return isSatisfied(state);
  }

  void sampleGoal(ob::State* state) const override {
    sampler_->sampleUniform(state);
    double* values = state->as<RealState>()->values;
    for (int i : box_.ConstrainedStates()) {
      const double lo = std::max(box_.lower[i], task_.state_lower[i]);
      const double hi = std::min(box_.upper[i], task_.state_upper[i]);
      values[i] = rng_.uniformReal(lo, hi);
    }
  }

  unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned int>::max(); }

 private:
  const DeterministicTask& task_;
  Box box_;
  ob::StateSamplerPtr sampler_;
  mutable ompl::RNG rng_;
};

/// A grid over the constrained states (positions), `cells` per dimension.
class BoxGrid : public oc::GridDecomposition {
 public:
  BoxGrid(int cells, const ob::RealVectorBounds& bounds, std::vector<int> states)
      : oc::GridDecomposition(cells, static_cast<int>(states.size()), bounds),
        states_(std::move(states)) {}

  void project(const ob::State* state, std::vector<double>& coord) const override {
    const double* values = state->as<RealState>()->values;
    coord.resize(states_.size());
    for (std::size_t i = 0; i < states_.size(); ++i) coord[i] = values[states_[i]];
  }

  void sampleFullState(const ob::StateSamplerPtr& sampler, const std::vector<double>& coord,
                       ob::State* state) const override {
    sampler->sampleUniform(state);
    double* values = state->as<RealState>()->values;
    for (std::size_t i = 0; i < states_.size(); ++i) values[states_[i]] = coord[i];
  }

  /// Centre of a cell, over the grid's states.
  std::vector<double> CellCentre(int region) const {
    std::vector<int> grid;
    regionToGridCoord(region, grid);
    std::vector<double> centre(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const double width = (getBounds().high[i] - getBounds().low[i]) / length_;
      centre[i] = getBounds().low[i] + (grid[i] + 0.5) * width;
    }
    return centre;
  }

  const std::vector<int>& states() const { return states_; }

 private:
  std::vector<int> states_;
};

/// Proposition p holds in a cell iff the cell's centre is inside box p. With a grid aligned to
/// every box edge, a cell is then inside box p entirely (up to its boundary) or not at all.
class BoxPropositions : public oc::PropositionalDecomposition {
 public:
  BoxPropositions(const std::shared_ptr<BoxGrid>& grid, std::vector<Box> boxes, int n)
      : oc::PropositionalDecomposition(grid), grid_(grid), boxes_(std::move(boxes)), n_(n) {}

  oc::World worldAtRegion(int region) override {
    oc::World world(getNumProps());
    const std::vector<double> centre = grid_->CellCentre(region);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n_);
    for (std::size_t i = 0; i < centre.size(); ++i) x[grid_->states()[i]] = centre[i];
    for (std::size_t p = 0; p < boxes_.size(); ++p) world[p] = boxes_[p].StrictlyContains(x);
    return world;
  }

  int getNumProps() const override { return static_cast<int>(boxes_.size()); }

 private:
  std::shared_ptr<BoxGrid> grid_;
  std::vector<Box> boxes_;
  int n_;
};

struct Spaces {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  oc::SpaceInformationPtr si;
};

Spaces MakeSpaces(const DeterministicTask& task, const OmplSettings& settings) {
  Spaces s;
  s.space = std::make_shared<ob::RealVectorStateSpace>(task.n());
  ob::RealVectorBounds state_bounds(task.n());
  for (int i = 0; i < task.n(); ++i) {
    state_bounds.setLow(i, task.state_lower[i]);
    state_bounds.setHigh(i, task.state_upper[i]);
  }
  s.space->setBounds(state_bounds);
  auto controls = std::make_shared<oc::RealVectorControlSpace>(s.space, task.m());
  ob::RealVectorBounds input_bounds(task.m());
  for (int i = 0; i < task.m(); ++i) {
    input_bounds.setLow(i, task.input_lower[i]);
    input_bounds.setHigh(i, task.input_upper[i]);
  }
  controls->setBounds(input_bounds);
  s.si = std::make_shared<oc::SpaceInformation>(s.space, controls);
  const oc::SpaceInformation* si = s.si.get();
  s.si->setStateValidityChecker([si, &task](const ob::State* state) {
    if (!si->satisfiesBounds(state)) return false;
    const Eigen::VectorXd x = StateVector(state, task.n());
    return std::all_of(task.avoid.begin(), task.avoid.end(),
                       [&x](const Box& box) { return box.StrictlyExcludes(x); });
  });
  s.si->setStatePropagator(std::make_shared<LinearStepPropagator>(s.si, task));
  s.si->setPropagationStepSize(task.dt);
  s.si->setMinMaxControlDuration(settings.min_steps, settings.max_steps);
  s.si->setup();
  return s;
}

/// The path as one input per step, and the states OMPL reports after each of its controls.
void Expand(const oc::PathControl& path, const DeterministicTask& task, OmplRun* run) {
  run->inputs.clear();
  run->reported.clear();
  run->reported.push_back({0, StateVector(path.getState(0), task.n())});
  for (std::size_t i = 0; i < path.getControlCount(); ++i) {
    const Eigen::VectorXd u = ControlVector(path.getControl(i), task.m());
    const unsigned int steps = WholeSteps(path.getControlDuration(i), task.dt);
    for (unsigned int k = 0; k < steps; ++k) run->inputs.push_back(u);
    run->reported.push_back(
        {static_cast<int>(run->inputs.size()), StateVector(path.getState(i + 1), task.n())});
  }
}

/// Sets the planner up and runs it for what is left of `time_limit` since `start_time`;
/// records time and status in `run`. True iff it found an exact solution.
bool SolveWithinBudget(ob::Planner* planner, Clock::time_point start_time, double time_limit,
                       OmplRun* run) {
  planner->setup();
  const double remaining = std::max(0.0, time_limit - SecondsSince(start_time));
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(remaining));
  run->seconds = SecondsSince(start_time);
  run->message = status.asString();
  run->solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  return run->solved;
}

void Quiet() { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); }

/// OMPL seeds every RNG it creates from one seed generator; reseeding it before each run
/// makes a run depend only on its seed (OMPL would log that seeding "already started").
void Seed(std::uint32_t seed) {
  Quiet();
  ompl::RNG::setSeed(std::max<std::uint32_t>(seed, 1));
}

/// Cells per dimension: the smallest count >= 10 (up to 200) that puts every finite box edge
/// on a cell boundary.
int AlignedGridCells(const DeterministicTask& task, const std::vector<int>& states,
                     const std::vector<Box>& boxes) {
  for (int cells = 10; cells <= 200; ++cells) {
    bool aligned = true;
    for (const Box& box : boxes) {
      for (int i : states) {
        const double lo = task.state_lower[i], hi = task.state_upper[i];
        for (double edge : {box.lower[i], box.upper[i]}) {
          if (!std::isfinite(edge) || edge <= lo || edge >= hi) continue;
          const double r = (edge - lo) / (hi - lo) * cells;
          if (std::abs(r - std::round(r)) > 1e-9) aligned = false;
        }
      }
    }
    if (aligned) return cells;
  }
  throw std::invalid_argument(task.name + ": no grid of up to 200 cells aligns with the boxes");
}

}  // namespace

OmplRun RunSst(const DeterministicTask& task, std::uint32_t seed, double time_limit,
               const OmplSettings& settings) {
  if (task.sequence.size() != 1) throw std::invalid_argument("SST takes one target box");
  OmplRun run;
  run.planner = "SST";
  Seed(seed);
  const Clock::time_point start_time = Clock::now();
  Spaces s = MakeSpaces(task, settings);
  auto pdef = std::make_shared<ob::ProblemDefinition>(s.si);
  ob::ScopedState<> start(s.space);
  for (int i = 0; i < task.n(); ++i) start[i] = task.start[i];
  pdef->addStartState(start);
  pdef->setGoal(std::make_shared<BoxGoal>(s.si, task, task.sequence.front()));
  // An infinite cost threshold: any solution is good enough, so SST stops at the first one.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(s.si);
  objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  pdef->setOptimizationObjective(objective);
  oc::SST planner(s.si);
  planner.setProblemDefinition(pdef);
  planner.setSelectionRadius(settings.sst_selection_radius);
  planner.setPruningRadius(settings.sst_pruning_radius);
  planner.setGoalBias(settings.sst_goal_bias);
  if (SolveWithinBudget(&planner, start_time, time_limit, &run))
    Expand(*pdef->getSolutionPath()->as<oc::PathControl>(), task, &run);
  return run;
}

OmplRun RunLtl(const DeterministicTask& task, std::uint32_t seed, double time_limit,
               const OmplSettings& settings) {
  OmplRun run;
  run.planner = "LTLPlanner";
  Seed(seed);
  const Clock::time_point start_time = Clock::now();
  Spaces s = MakeSpaces(task, settings);

  // Propositions 0..S-1: the targets in order; S..: the boxes to avoid.
  std::vector<Box> boxes = task.sequence;
  boxes.insert(boxes.end(), task.avoid.begin(), task.avoid.end());
  std::vector<int> states;
  for (const Box& box : boxes)
    for (int i : box.ConstrainedStates())
      if (std::find(states.begin(), states.end(), i) == states.end()) states.push_back(i);
  std::sort(states.begin(), states.end());
  run.grid_cells = AlignedGridCells(task, states, boxes);
  ob::RealVectorBounds grid_bounds(static_cast<unsigned int>(states.size()));
  for (std::size_t j = 0; j < states.size(); ++j) {
    grid_bounds.setLow(j, task.state_lower[states[j]]);
    grid_bounds.setHigh(j, task.state_upper[states[j]]);
  }
  auto grid = std::make_shared<BoxGrid>(run.grid_cells, grid_bounds, states);
  auto decomposition = std::make_shared<BoxPropositions>(grid, boxes, task.n());

  const unsigned int props = static_cast<unsigned int>(boxes.size());
  std::vector<unsigned int> sequence, avoid;
  for (unsigned int p = 0; p < task.sequence.size(); ++p) sequence.push_back(p);
  for (unsigned int p = task.sequence.size(); p < props; ++p) avoid.push_back(p);
  oc::AutomatonPtr cosafety = oc::Automaton::SequenceAutomaton(props, sequence);
  oc::AutomatonPtr safety = oc::Automaton::AvoidanceAutomaton(props, avoid);
  auto product = std::make_shared<oc::ProductGraph>(decomposition, cosafety, safety);
  auto ltlsi = std::make_shared<oc::LTLSpaceInformation>(s.si, product);
  auto pdef = std::make_shared<oc::LTLProblemDefinition>(ltlsi);
  ob::ScopedState<> start(s.space);
  for (int i = 0; i < task.n(); ++i) start[i] = task.start[i];
  pdef->addLowerStartState(start.get());
  oc::LTLPlanner planner(ltlsi, product);
  planner.setProblemDefinition(pdef);
  if (SolveWithinBudget(&planner, start_time, time_limit, &run))
    Expand(*pdef->getLowerSolutionPath()->as<oc::PathControl>(), task, &run);
  return run;
}

}  // namespace idprtl::peers
