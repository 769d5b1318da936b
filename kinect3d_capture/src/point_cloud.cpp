#include "kinect3d_capture/point_cloud.h"

#include <limits>

namespace kinect3d {

pcl::PointCloud<pcl::PointXYZRGB>::Ptr frameToCloud(const RGBDFrame& frame, const CloudOptions& options) {
  frame.validate("frameToCloud");
  const int stride = std::max(1, options.stride);
  const bool use_mask = options.use_mask && frame.hasMask();
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  const int out_w = (frame.width() + stride - 1) / stride, out_h = (frame.height() + stride - 1) / stride;
  if (options.organized) {
    cloud->width = out_w;
    cloud->height = out_h;
    cloud->is_dense = false;
    cloud->points.resize(static_cast<size_t>(out_w) * out_h);
  } else {
    cloud->points.reserve(static_cast<size_t>(out_w) * out_h / 2);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const CameraIntrinsics& k = frame.intrinsics;
  for (int v = 0, ov = 0; v < frame.height(); v += stride, ++ov) {
    const float* d = frame.depth.ptr<float>(v);
    const uint8_t* m = use_mask ? frame.mask.ptr<uint8_t>(v) : nullptr;
    const cv::Vec3b* c = frame.hasColor() ? frame.rgb.ptr<cv::Vec3b>(v) : nullptr;
    for (int u = 0, ou = 0; u < frame.width(); u += stride, ++ou) {
      const float z = d[u];
      const bool valid = z > options.min_depth && z < options.max_depth && (!m || m[u] > 0);
      pcl::PointXYZRGB p;
      if (valid) {
        const Eigen::Vector3f xyz = k.backProject(static_cast<float>(u), static_cast<float>(v), z);
        p.x = xyz.x();
        p.y = xyz.y();
        p.z = xyz.z();
      } else {
        p.x = p.y = p.z = nan;
      }
      if (c) {
        p.r = c[u][0];
        p.g = c[u][1];
        p.b = c[u][2];
      } else {
        p.r = p.g = p.b = 255;
      }
      if (options.organized) {
        cloud->points[static_cast<size_t>(ov) * out_w + ou] = p;
      } else if (valid) {
        cloud->points.push_back(p);
      }
    }
  }
  if (!options.organized) {
    cloud->width = static_cast<uint32_t>(cloud->points.size());
    cloud->height = 1;
    cloud->is_dense = true;
  }
  return cloud;
}

}  // namespace kinect3d
