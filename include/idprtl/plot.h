#pragma once
// SVG plots of a problem and a plan: predicate regions, the mean path, covariance ellipses
// at the atoms' chance level, start, loop start and the cells visited. Written directly.

#include <string>
#include <vector>

#include "idprtl/plan.h"
#include "idprtl/problem.h"

namespace idprtl {

struct PlotOptions {
  /// Views as pairs of state names, e.g. {{"px", "py"}, {"px", "pz"}}. Empty: the default —
  /// a top view and a side view when the first three states are observed positions,
  /// otherwise the first two states (a 1-D system plots its state against the step).
  std::vector<std::pair<std::string, std::string>> views;
  /// Draw a covariance ellipse every this many steps (and at the start and loop start).
  int ellipse_every = 4;
  /// Extra trajectories (for example simulated runs), drawn thin beneath the plan.
  std::vector<std::vector<Eigen::VectorXd>> extra_paths;
  std::string title;
  /// Names of the discrete cells (plan file `discrete_path.cells`), for the legend.
  std::vector<std::string> cell_names;
};

/// The SVG text. `plan` may be null (regions only). Throws SpecError for unknown state names
/// in `views` (key "--dims").
std::string PlotSvg(const Problem& problem, const Plan* plan, const PlotOptions& options = {});

/// Parses "--dims a,b" into one view. Throws SpecError naming the option.
std::pair<std::string, std::string> ParseDims(const Problem& problem, const std::string& dims);

}  // namespace idprtl
