// The feasibility search's noise-margin hooks (control/noise_margin.h): the tests of a cell's
// required set and of the executed inputs' back-off on the margin's Sigma, and Sigma at a
// vertex.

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

bool SearchCall::MarginHolds(int cell, const Eigen::VectorXd& mean, const Eigen::MatrixXd& Sigma) const {
  if (!margin_.active()) return true;
  margin_scratch_ = margin_.State(Sigma);
  return margin_tests_[cell].Holds(mean, margin_scratch_);
}

bool SearchCall::MarginInputsHold(const Eigen::VectorXd& u, const Eigen::MatrixXd& Sigma) const {
  if (!margin_.active()) return true;
  margin_scratch_ = margin_.Estimate(Sigma);
  return chance_.InputsHold(u, margin_scratch_);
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

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
