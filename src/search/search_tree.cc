// The feasibility search's tree and nearest-neighbour bookkeeping: the sampling boxes of the
// cells (NodeBox), the belief embedding, the choice of cell and of the best near vertex,
// Drain's witnesses (AddVertex), SST pruning, and the run positions along a branch.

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
// marginals). In the search's units (search_units.h).
void Embed(const Belief& b, const Eigen::VectorXd& factor, std::vector<double>* point) {
  const int n = static_cast<int>(b.mean.size());
  point->resize(2 * n);
  for (int i = 0; i < n; ++i) {
    (*point)[i] = factor(i) * b.mean(i);
    (*point)[n + i] = factor(i) * std::sqrt(std::max(0.0, b.covariance(i, i)));
  }
}

double VertexCost(const Belief& b, const Eigen::VectorXd& factor, int depth) {
  // Feasibility, not optimality, is the goal: the representative of a witness is the most
  // certain belief near it; the step count only breaks ties.
  double trace = 0.0;
  for (Eigen::Index i = 0; i < factor.size(); ++i) trace += factor(i) * factor(i) * b.covariance(i, i);
  return trace + 1e-6 * depth;
}

std::optional<Eigen::VectorXd> SearchCall::SampleMean(int cell) {
  const Eigen::VectorXd& lo = boxes_lower_[cell];
  const Eigen::VectorXd& hi = boxes_upper_[cell];
  if ((lo.array() > hi.array()).any()) return std::nullopt;
  Eigen::VectorXd m(n_);
  auto draw = [&]() -> bool {
    for (int attempt = 0; attempt < 100; ++attempt) {
      for (int j = 0; j < n_; ++j) m(j) = lo(j) + (hi(j) - lo(j)) * Uniform();
      if (HoldsMean(cell, m)) return true;
    }
    return false;
  };
  if (info_noise_ && Uniform() < opt_.information_share) {
    // The most informative of a few draws (Options::information_share).
    std::optional<Eigen::VectorXd> best;
    double best_score = -kInfinity;
    for (int c = 0; c < opt_.information_candidates; ++c) {
      if (!draw()) break;
      const double score = Information(m);
      if (!best || score > best_score) best = m, best_score = score;
    }
    return best;
  }
  if (draw()) return m;
  return std::nullopt;
}

// Mutual information of one measurement at m about a belief of covariance S (the initial one
// plus the disturbance): log det(I + W^-1/2 C S C' W^-1/2). Invariant to the units of the
// states (C S C' does not change) and of the outputs (W and C S C' scale alike).
double SearchCall::Information(const Eigen::VectorXd& m) {
  try {
    info_noise_->Evaluate(m, &info_w_);
  } catch (const std::exception&) {
    return -kInfinity;  // W not defined here: never preferred
  }
  const int p = static_cast<int>(info_w_.rows());
  Eigen::VectorXd inv_sqrt(p);
  for (int i = 0; i < p; ++i) inv_sqrt(i) = 1.0 / std::sqrt(std::max(info_w_(i, i), 1e-300));
  Eigen::MatrixXd M = inv_sqrt.asDiagonal() * info_gram_ * inv_sqrt.asDiagonal();
  M.diagonal().array() += 1.0;
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return -kInfinity;
  return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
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
  Embed(vx.belief, units_.state_factor, &point_);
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
                          const std::vector<Eigen::VectorXd>& inputs, const Eigen::MatrixXd* margin,
                          unsigned met) {
  const int depth = tree_.vertices[parent].depth + static_cast<int>(inputs.size());
  if (prune_ && prune_->Prunes(met, b.mean, depth)) {
    ++result_.deadline_pruned;
    return kDeadlinePruned;
  }
  Cell& c = tree_.cells[cell];
  Embed(b, units_.state_factor, &point_);
  const double cost = VertexCost(b, units_.state_factor, depth);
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
  vx.deadline_met = met;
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

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
