#pragma once
// The nearest point of a cloud to a query point, for the inner loops of ICP (sift_icp.h) and the
// overlaps of Algorithm 3.1 (loop_closure_detector.h): FLANN's single KD-tree, the index and parameters
// pcl::KdTreeFLANN builds (KDTreeSingleIndex, 15 points per leaf, L2 on x, y, z, exact search), so the
// neighbours are the same, searched without what pcl::KdTreeFLANN::nearestKSearch costs around each
// query: FLANN's knnSearch opens an OpenMP parallel region per call (a nested one inside our parallel
// loops over edges, views or overlaps) and PCL allocates the result vectors. Measured with perf on
// `bench alignment` (box, 75 views, 2 cores): libgomp and its futex calls took as much CPU as the tree
// search itself. The search here walks FLANN's tree (KDTreeSingleIndex::findNeighbors) into a one-point
// result set; the tree is built once per cloud and may be shared by every thread and every pair of views
// that needs it (queries are const). The k nearest and the radius search are PCL's too (model evaluation's
// point spacing and plane flatness), on this one tree.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

class NearestNeighbourSearch {
 public:
  using ConstPtr = std::shared_ptr<const NearestNeighbourSearch>;
  NearestNeighbourSearch();
  explicit NearestNeighbourSearch(const ViewCloud& cloud);
  ~NearestNeighbourSearch();
  NearestNeighbourSearch(const NearestNeighbourSearch&) = delete;
  NearestNeighbourSearch& operator=(const NearestNeighbourSearch&) = delete;

  /// Builds the tree over the cloud's finite points (x, y, z); an empty cloud gives an empty search.
  void setInputCloud(const ViewCloud& cloud);
  /// Points in the tree (the cloud's finite ones).
  size_t size() const { return index_of_.size(); }
  bool empty() const { return index_of_.empty(); }

  /// The cloud's point nearest to `query`: its index into the cloud given to setInputCloud and the
  /// squared distance (m^2). False (and index -1) when the tree is empty.
  bool nearest(const Eigen::Vector3f& query, int& index, float& squared_distance) const;
  /// ... among the points within sqrt(max_squared_distance) of `query` (inclusive): the same point as
  /// the unbounded search when that one is this close, false otherwise; the tree prunes every branch
  /// farther than the bound, so a query with no point near costs a few nodes. For tests of "a point
  /// within r" (overlaps, fitness) rather than for ICP pairs whose distance statistics see every pair.
  bool nearest(const Eigen::Vector3f& query, float max_squared_distance, int& index, float& squared_distance) const;
  /// The cloud's `k` points nearest to `query`, nearest first, as pcl::KdTreeFLANN::nearestKSearch finds
  /// them (FLANN's KNNSimpleResultSet: the same points, ties included): their indices into the cloud and
  /// squared distances (m^2). Returns how many were found (fewer than k when the tree holds fewer).
  size_t nearestK(const Eigen::Vector3f& query, size_t k, std::vector<int>& indices,
                  std::vector<float>& squared_distances) const;
  /// The cloud's points strictly closer to `query` than sqrt(squared_radius), as
  /// pcl::KdTreeFLANN::radiusSearch finds them (FLANN's RadiusResultSet), nearest first: their indices
  /// into the cloud. Returns how many.
  size_t withinRadius(const Eigen::Vector3f& query, float squared_radius, std::vector<int>& indices) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
  std::vector<int> index_of_;  ///< Tree point -> cloud index (non-finite points are left out).
};

}  // namespace kinect3d
