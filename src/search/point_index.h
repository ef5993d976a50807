#pragma once
// A dynamic Euclidean point index over nanoflann (private to the search): points are added
// and removed one at a time; nearest and radius queries stay logarithmic at 1e5 points.
// Up to kLinearPoints points (live or removed) it scans them instead and builds no tree: a
// search tree of a few hundred vertices answers its queries faster by a scan than through
// nanoflann's dynamic index, which also rebuilds its sub-trees as points come. The kd-tree is
// built, from all points so far, when the index grows past that. The answers are the same
// (the same squared distances, summed in the same order; Within sorts as before); only a
// tie for the nearest point may be broken differently (here: the smallest id).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <utility>
#include <vector>

namespace idprtl::internal {

class PointIndex {
 public:
  /// Points (live or removed) up to which queries scan rather than use the kd-tree.
  static constexpr std::size_t kLinearPoints = 64;

  explicit PointIndex(int dim) : cloud_{dim, {}} {}
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  int dim() const { return cloud_.dim; }
  int size() const { return live_; }

  /// Adds a point carrying `owner`; returns its id.
  std::size_t Add(const double* point, int owner) {
    const std::size_t id = owner_.size();
    cloud_.data.insert(cloud_.data.end(), point, point + cloud_.dim);
    owner_.push_back(owner);
    ++live_;
    if (tree_) {
      tree_->addPoints(id, id);
    } else if (owner_.size() > kLinearPoints) {
      // nanoflann's constructor indexes every point of the cloud so far (0..id).
      tree_ = std::make_unique<Tree>(cloud_.dim, cloud_,
                                     nanoflann::KDTreeSingleIndexAdaptorParams(16), 1u << 24);
      for (std::size_t i = 0; i <= id; ++i)
        if (owner_[i] < 0) tree_->removePoint(i);
    }
    return id;
  }

  void Remove(std::size_t id) {
    if (id < owner_.size() && owner_[id] >= 0) {
      if (tree_) tree_->removePoint(id);
      owner_[id] = -1;
      --live_;
    }
  }

  /// Owner of the nearest live point (or -1 if empty) and its distance.
  int Nearest(const double* query, double* distance) const {
    if (live_ == 0) return -1;
    std::size_t index = 0;
    double dist2 = 0.0;
    if (!tree_) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < owner_.size(); ++i) {
        if (owner_[i] < 0) continue;
        const double d2 = Distance2(query, i);
        if (d2 < best) best = d2, index = i;
      }
      if (distance) *distance = std::sqrt(best);
      return owner_[index];
    }
    nanoflann::KNNResultSet<double, std::size_t> result(1);
    result.init(&index, &dist2);
    tree_->findNeighbors(result, query, nanoflann::SearchParams());
    if (result.size() == 0) return -1;
    if (distance) *distance = std::sqrt(dist2);
    return owner_[index];
  }

  /// Owners of the live points within `radius` of the query, with their distances, in
  /// increasing distance (ties by id, so the order is deterministic).
  void Within(const double* query, double radius, std::vector<std::pair<int, double>>* out) const {
    out->clear();
    if (live_ == 0) return;
    std::vector<std::pair<std::size_t, double>>& found = found_;
    found.clear();
    if (!tree_) {
      const double r2 = radius * radius;
      for (std::size_t i = 0; i < owner_.size(); ++i) {
        if (owner_[i] < 0) continue;
        const double d2 = Distance2(query, i);
        if (d2 < r2) found.emplace_back(i, d2);  // nanoflann's RadiusResultSet: dist < radius
      }
    } else {
      nanoflann::RadiusResultSet<double, std::size_t> result(radius * radius, found);
      tree_->findNeighbors(result, query, nanoflann::SearchParams());
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second < b.second : a.first < b.first;
    });
    for (const auto& [index, dist2] : found) out->emplace_back(owner_[index], std::sqrt(dist2));
  }

 private:
  struct Cloud {
    int dim;
    std::vector<double> data;
    std::size_t kdtree_get_point_count() const { return data.size() / dim; }
    double kdtree_get_pt(std::size_t index, std::size_t d) const { return data[index * dim + d]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree =
      nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud,
                                                 -1, std::size_t>;

  // nanoflann's L2_Simple_Adaptor: the squared differences summed over the dimensions in order.
  double Distance2(const double* query, std::size_t i) const {
    const double* p = cloud_.data.data() + i * cloud_.dim;
    double sum = 0.0;
    for (int d = 0; d < cloud_.dim; ++d) {
      const double diff = query[d] - p[d];
      sum += diff * diff;
    }
    return sum;
  }

  Cloud cloud_;
  std::unique_ptr<Tree> tree_;  // null up to kLinearPoints points
  mutable std::vector<std::pair<std::size_t, double>> found_;  // Within's scratch
  std::vector<int> owner_;  // -1 once removed
  int live_ = 0;
};

}  // namespace idprtl::internal
