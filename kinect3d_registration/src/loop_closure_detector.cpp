#include "kinect3d_registration/loop_closure_detector.h"

#include <algorithm>
#include <cmath>

#include "kinect3d_registration/nearest_neighbour_search.h"

namespace kinect3d {

namespace {

double overlapWithTree(const ViewCloud& source, const ViewCloud& target, const NearestNeighbourSearch& tree,
                       double distance, double min_cos) {
  if (source.empty() || target.empty()) return 0.0;
  int index;
  float squared;
  const float max_squared = static_cast<float>(distance * distance);
  size_t overlapping = 0;
  for (const ViewPoint& p : source.points) {
    if (!tree.nearest(p.getVector3fMap(), max_squared, index, squared)) continue;
    const ViewPoint& q = target.points[index];
    const double cos = p.normal_x * q.normal_x + p.normal_y * q.normal_y + p.normal_z * q.normal_z;
    if (std::isfinite(cos) && cos < min_cos) continue;  // points without normals count on distance alone
    ++overlapping;
  }
  return static_cast<double>(overlapping) / static_cast<double>(source.size());
}

}  // namespace

double LoopClosureDetector::overlapFraction(const ViewCloud& source, const ViewCloud& target) const {
  if (source.empty() || target.empty()) return 0.0;
  return overlapFraction(source, target, NearestNeighbourSearch(target));
}

double LoopClosureDetector::overlapFraction(const ViewCloud& source, const ViewCloud& target,
                                            const NearestNeighbourSearch& target_search) const {
  return overlapWithTree(source, target, target_search, parameters_.overlap_distance,
                         std::cos(parameters_.max_normal_angle_deg * M_PI / 180.0));
}

void LoopClosureDetector::detect(const std::vector<ViewCloud::ConstPtr>& clouds, LoopClosureCandidate& loop,
                                 Eigen::MatrixXd* fractions) const {
  loop = LoopClosureCandidate();
  const int n = static_cast<int>(clouds.size());
  std::vector<ViewCloud::Ptr> sampled(n);
  std::vector<NearestNeighbourSearch> trees(n);
  for (int i = 0; i < n; ++i) {
    sampled[i].reset(new ViewCloud);
    if (!clouds[i] || clouds[i]->empty()) continue;
    if (parameters_.voxel_size > 0.f)
      voxelDownsample(*clouds[i], parameters_.voxel_size, *sampled[i]);
    else
      *sampled[i] = *clouds[i];
    trees[i].setInputCloud(*sampled[i]);
  }
  const double min_cos = std::cos(parameters_.max_normal_angle_deg * M_PI / 180.0);
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(n, n);
  // O(n^2) overlaps (75 views: 2,775 pairs): the rows in parallel (the KD-trees are only read).
  const int min_gap = std::max(2, static_cast<int>(std::ceil(parameters_.min_loop_fraction * n)));
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n; ++i) {
    // Step 2 reads f(i, j) and f(i, j - 1) for j >= i + min_gap only: the pairs nearer are not computed
    // unless the caller asks for the whole matrix.
    for (int j = fractions ? i + 1 : i + min_gap - 1; j < n; ++j) {
      if (sampled[j]->empty()) continue;
      f(i, j) = overlapWithTree(*sampled[i], *sampled[j], trees[j], parameters_.overlap_distance, min_cos);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + min_gap; j < n; ++j) {
      // Algorithm 3.1 step 2: the overlap with j rises above the one with j - 1 and the threshold.
      if (f(i, j) > f(i, j - 1) && f(i, j) > parameters_.min_overlap && f(i, j) > loop.overlap) {
        loop.found = true;
        loop.start = i;
        loop.end = j;
        loop.overlap = f(i, j);
      }
    }
  }
  if (fractions) *fractions = f;
}

}  // namespace kinect3d
