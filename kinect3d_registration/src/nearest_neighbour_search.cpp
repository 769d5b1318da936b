#include "kinect3d_registration/nearest_neighbour_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/result_set.h>

namespace kinect3d {

namespace {

/// FLANN's result set interface for k = 1, as KNNSimpleResultSet with capacity 1 keeps it (a strictly
/// closer point replaces the one held), without its heap-allocated storage per query.
class NearestResult : public flann::ResultSet<float> {
 public:
  NearestResult() = default;
  /// Only points closer than `bound` (squared) are taken; the tree skips branches beyond it.
  explicit NearestResult(float bound) : distance_(bound) {}
  bool full() const override { return found_; }
  void addPoint(float dist, size_t index) override {
    if (dist >= distance_) return;
    distance_ = dist;
    index_ = index;
    found_ = true;
  }
  float worstDist() const override { return distance_; }
  bool found() const { return found_; }
  size_t index() const { return index_; }
  float distance() const { return distance_; }

 private:
  float distance_ = std::numeric_limits<float>::max();
  size_t index_ = 0;
  bool found_ = false;
};

}  // namespace

struct NearestNeighbourSearch::Tree {
  std::vector<float> points;  // x, y, z per tree point (FLANN keeps a reordered copy; this outlives it)
  std::unique_ptr<flann::KDTreeSingleIndex<flann::L2_Simple<float>>> index;
};

NearestNeighbourSearch::NearestNeighbourSearch() = default;
NearestNeighbourSearch::NearestNeighbourSearch(const ViewCloud& cloud) { setInputCloud(cloud); }
NearestNeighbourSearch::~NearestNeighbourSearch() = default;

void NearestNeighbourSearch::setInputCloud(const ViewCloud& cloud) {
  tree_.reset();
  index_of_.clear();
  auto tree = std::make_unique<Tree>();
  tree->points.reserve(3 * cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const ViewPoint& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    tree->points.insert(tree->points.end(), {p.x, p.y, p.z});
    index_of_.push_back(static_cast<int>(i));
  }
  if (index_of_.empty()) return;
  const flann::Matrix<float> data(tree->points.data(), index_of_.size(), 3);
  tree->index = std::make_unique<flann::KDTreeSingleIndex<flann::L2_Simple<float>>>(
      data, flann::KDTreeSingleIndexParams(15));  // pcl::KdTreeFLANN's leaf size
  tree->index->buildIndex();
  tree_ = std::move(tree);
}

bool NearestNeighbourSearch::nearest(const Eigen::Vector3f& query, int& index, float& squared_distance) const {
  return nearest(query, std::numeric_limits<float>::max(), index, squared_distance);
}

bool NearestNeighbourSearch::nearest(const Eigen::Vector3f& query, float max_squared_distance, int& index,
                                     float& squared_distance) const {
  index = -1;
  squared_distance = std::numeric_limits<float>::max();
  if (!tree_) return false;
  // FLANN takes points strictly closer than the result set's worst distance: start just above the bound
  // so that a point exactly at it counts.
  NearestResult result(max_squared_distance < std::numeric_limits<float>::max()
                           ? std::nextafter(max_squared_distance, std::numeric_limits<float>::max())
                           : max_squared_distance);
  const float q[3] = {query.x(), query.y(), query.z()};
  tree_->index->findNeighbors(result, q, flann::SearchParams(-1, 0.0f, true));  // exact, as PCL searches
  if (!result.found()) return false;
  index = index_of_[result.index()];
  squared_distance = result.distance();
  return true;
}

size_t NearestNeighbourSearch::nearestK(const Eigen::Vector3f& query, size_t k, std::vector<int>& indices,
                                        std::vector<float>& squared_distances) const {
  indices.clear();
  squared_distances.clear();
  if (!tree_ || k == 0) return 0;
  k = std::min(k, index_of_.size());
  flann::KNNSimpleResultSet<float> result(k);  // what FLANN's knnSearch uses for k <= 250, as PCL calls it
  const float q[3] = {query.x(), query.y(), query.z()};
  tree_->index->findNeighbors(result, q, flann::SearchParams(-1, 0.0f, true));
  std::vector<size_t> found(k);
  squared_distances.resize(k);
  result.copy(found.data(), squared_distances.data(), k);
  const size_t n = result.size();
  squared_distances.resize(n);
  indices.reserve(n);
  for (size_t i = 0; i < n; ++i) indices.push_back(index_of_[found[i]]);
  return n;
}

size_t NearestNeighbourSearch::withinRadius(const Eigen::Vector3f& query, float squared_radius,
                                            std::vector<int>& indices) const {
  indices.clear();
  if (!tree_) return 0;
  flann::RadiusResultSet<float> result(squared_radius);
  const float q[3] = {query.x(), query.y(), query.z()};
  tree_->index->findNeighbors(result, q, flann::SearchParams(-1, 0.0f, true));
  const size_t n = result.size();
  std::vector<size_t> found(n);
  std::vector<float> distances(n);
  result.copy(found.data(), distances.data(), n, true);
  indices.reserve(n);
  for (size_t i = 0; i < n; ++i) indices.push_back(index_of_[found[i]]);
  return n;
}

}  // namespace kinect3d
