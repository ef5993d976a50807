// Internal to the feasibility search (feasibility_search.cc): the search tree and its
// nearest-neighbour bookkeeping (Sparse-RRT / SST): vertices, the per-cell indexes of active
// vertices and of Drain's witnesses, and the belief embedding they index.

#pragma once

#include <chrono>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "idprtl/belief.h"
#include "idprtl/problem.h"
#include "search/point_index.h"

namespace idprtl {
namespace internal {
namespace fsearch {

using Clock = std::chrono::steady_clock;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A vertex of the search tree: the belief at the end of the segment from its parent. All
// positions of the segment but the last are in the parent's cell; the last is in `cell`.
struct Vertex {
  int parent = -1;
  int cell = 0;
  int depth = 0;  // position of the vertex in the run (steps from the root)
  unsigned deadline_met = 0;  // deadlines (DeadlinePrune) whose region the branch's means met
  Belief belief;
  Eigen::MatrixXd estimate;             // D (closed_loop only; empty under mlo)
  Eigen::MatrixXd margin;               // the noise margin's Sigma (noise_margin.h; empty if inactive)
  std::vector<Eigen::VectorXd> inputs;  // the segment from the parent
  double cost = 0.0;
  bool alive = true;
  bool active = false;
  int children = 0;
  std::size_t active_point = 0;  // id in the cell's active index while active
};

struct Cell {
  std::unique_ptr<internal::PointIndex> active;     // active vertices
  std::unique_ptr<internal::PointIndex> witnesses;  // Drain's witnesses
  std::vector<int> representative;                  // per witness: its vertex, or -1
};

// A tree valid for the required-set prefix `required` (its cells 0..size-1).
struct Tree {
  std::vector<std::vector<int>> required;
  std::vector<Vertex> vertices;
  std::vector<Cell> cells;
  long long alive = 0;
  const Problem* deadlines = nullptr;  // the Options::deadlines it was grown with (its vertices' deadline_met)
};
// Bounding box of the means at which a propositional node can hold (axis-aligned literals
// only; others leave the box unbounded). An empty box has lower > upper somewhere.
void NodeBox(const Problem& pb, int node, Eigen::VectorXd* lower, Eigen::VectorXd* upper);

// The embedding of a belief for the nearest-neighbour index: [m; sqrt(diag S)]. Its Euclidean
// distance is the 2-Wasserstein distance between the product-of-marginals Gaussians, a lower
// bound of the 2-Wasserstein distance of the beliefs (any coupling of the joints couples the
// marginals). In the search's units (search_units.h): entry i is scaled by factor(i), so the
// distances do not depend on the spec's units.
void Embed(const Belief& b, const Eigen::VectorXd& factor, std::vector<double>* point);

// tr(D S D) with D = diag(factor) (the search's units), plus 1e-6 per step.
double VertexCost(const Belief& b, const Eigen::VectorXd& factor, int depth);

}  // namespace fsearch
}  // namespace internal
}  // namespace idprtl
