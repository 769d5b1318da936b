#include "kinect3d_registration/partial_cloud.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include <opencv2/imgproc.hpp>

#include <pcl/common/io.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/search/kdtree.h>

#include "kinect3d_capture/point_cloud.h"

namespace kinect3d {

void voxelDownsample(const ViewCloud& input, float voxel_size, ViewCloud& output) {
  if (voxel_size <= 0.0f || input.empty()) {
    output = input;
    return;
  }
  pcl::VoxelGrid<ViewPoint> grid;
  grid.setInputCloud(input.makeShared());
  grid.setLeafSize(voxel_size, voxel_size, voxel_size);
  grid.setDownsampleAllData(true);  // average colour and normals too, not only xyz
  ViewCloud filtered;
  grid.filter(filtered);
  output.clear();
  output.reserve(filtered.size());
  for (auto p : filtered.points) {
    const Eigen::Vector3f n = p.getNormalVector3fMap();
    const float len = n.norm();
    if (!(len > 1e-3f)) continue;  // opposite normals cancelled out: no reliable direction
    p.getNormalVector3fMap() = n / len;
    output.push_back(p);
  }
  output.width = static_cast<uint32_t>(output.size());
  output.height = 1;
  output.is_dense = true;
}

void estimateNormals(ViewCloud& cloud, float radius, int min_neighbours, const Eigen::Vector3f& viewpoint) {
  if (cloud.empty()) return;
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::copyPointCloud(cloud, *xyz);
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  std::vector<int> indices;
  std::vector<float> distances;
  ViewCloud kept;
  kept.reserve(cloud.size());
  const int needed = std::max(3, min_neighbours);
  for (size_t i = 0; i < cloud.size(); ++i) {
    // One radius search per point serves both the neighbour-count test (PCA normals of 3-5 noisy
    // Kinect points point anywhere) and PCL's plane fit.
    if (tree.radiusSearch(static_cast<int>(i), radius, indices, distances) < needed) continue;
    Eigen::Vector4f plane;
    float curvature = 0.0f;
    if (!pcl::computePointNormal(*xyz, indices, plane, curvature)) continue;
    ViewPoint p = cloud[i];
    pcl::flipNormalTowardsViewpoint(p, viewpoint.x(), viewpoint.y(), viewpoint.z(), plane);
    if (!std::isfinite(plane[0])) continue;
    p.normal_x = plane[0];
    p.normal_y = plane[1];
    p.normal_z = plane[2];
    p.curvature = curvature;
    kept.push_back(p);
  }
  kept.width = static_cast<uint32_t>(kept.size());
  kept.height = 1;
  kept.is_dense = true;
  kept.header = cloud.header;
  cloud.swap(kept);
}

int superResolutionFactor(const RGBDFrame& frame) {
  int factor = 1;
  for (const std::string& s : frame.steps) {
    if (s.rfind("superres_x", 0) != 0) continue;
    const int k = std::atoi(s.c_str() + 10);
    if (k > 1) factor *= k;
  }
  return factor;
}

void PartialCloudBuilder::compute(const RGBDFrame& frame, ViewCloud& cloud) const {
  frame.validate("partial cloud");
  cloud.clear();
  // Work on the bounding box of the object pixels only (a small object fills a few percent of a
  // 640x480 frame): crop the images and shift the principal point.
  cv::Mat valid =
      (frame.depth == frame.depth) & (frame.depth > parameters_.min_depth) & (frame.depth < parameters_.max_depth);
  if (parameters_.use_mask && frame.hasMask()) valid &= frame.mask > 0;
  cv::Rect roi = cv::boundingRect(valid);
  if (roi.area() == 0) return;
  roi = cv::Rect(roi.x - 2, roi.y - 2, roi.width + 4, roi.height + 4) & cv::Rect(0, 0, frame.width(), frame.height());
  RGBDFrame crop;
  crop.depth = frame.depth(roi);
  if (frame.hasColor()) crop.rgb = frame.rgb(roi);
  if (frame.hasMask()) crop.mask = frame.mask(roi);
  crop.intrinsics = frame.intrinsics;
  crop.intrinsics.width = roi.width;
  crop.intrinsics.height = roi.height;
  crop.intrinsics.cx -= roi.x;
  crop.intrinsics.cy -= roi.y;

  CloudOptions options;
  options.use_mask = parameters_.use_mask;
  options.min_depth = parameters_.min_depth;
  options.max_depth = parameters_.max_depth;
  options.organized = true;
  const auto coloured = frameToCloud(crop, options);
  // Normals on the pixel grid (PCL integral images, O(pixels)) rather than a radius search per
  // point, which costs several times more. The window spans 2 normal_radius on the surface at the
  // object's mean depth (PCL's depth-dependent smoothing assumes millimetres) and shrinks at depth jumps.
  const double z_mean = cv::mean(frame.depth, valid)[0];
  pcl::IntegralImageNormalEstimation<pcl::PointXYZRGB, pcl::Normal> estimator;
  estimator.setNormalEstimationMethod(estimator.AVERAGE_3D_GRADIENT);
  estimator.setDepthDependentSmoothing(false);
  estimator.setMaxDepthChangeFactor(parameters_.max_depth_change_factor /
                                    static_cast<float>(superResolutionFactor(frame)));
  estimator.setNormalSmoothingSize(
      std::max(3.0f, static_cast<float>(2.0 * parameters_.normal_radius * frame.intrinsics.fx / z_mean)));
  estimator.setViewPoint(0.0f, 0.0f, 0.0f);
  estimator.setInputCloud(coloured);
  pcl::PointCloud<pcl::Normal> normals;
  estimator.compute(normals);
  ViewCloud full;
  full.reserve(coloured->size());
  for (size_t i = 0; i < coloured->size(); ++i) {
    const auto& c = (*coloured)[i];
    const auto& n = normals[i];
    if (!std::isfinite(c.z) || !std::isfinite(n.normal_x) || !std::isfinite(n.normal_z)) continue;
    ViewPoint p;
    p.x = c.x;
    p.y = c.y;
    p.z = c.z;
    p.rgba = c.rgba;
    p.normal_x = n.normal_x;
    p.normal_y = n.normal_y;
    p.normal_z = n.normal_z;
    p.curvature = n.curvature;
    full.push_back(p);
  }
  full.width = static_cast<uint32_t>(full.size());
  full.height = 1;
  full.is_dense = true;
  voxelDownsample(full, parameters_.voxel_size, cloud);
}

}  // namespace kinect3d
