#include "kinect3d_denoise/joint_bilateral_hole_filler.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void JointBilateralHoleFiller::compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& filled,
                                       const cv::Mat& fill_region) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("JBF hole filling: depth must be CV_32FC1");
  if (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size())
    throw InputError("JBF hole filling: colour image must be CV_8UC3 of the depth image's size");
  if (!fill_region.empty() && (fill_region.type() != CV_8UC1 || fill_region.size() != depth_m.size()))
    throw InputError("JBF hole filling: fill region must be CV_8UC1 of the depth image's size");
  cv::Mat guide;
  rgb.convertTo(guide, CV_32FC3);  // ximgproc wants guide and source of the same depth
  cv::Mat depth(depth_m.size(), CV_32FC1), known(depth_m.size(), CV_32FC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* d = depth.ptr<float>(v);
    float* k = known.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const bool valid = std::isfinite(in[u]) && in[u] > 0.f;
      d[u] = valid ? in[u] : 0.f;
      k[u] = valid ? 1.f : 0.f;
    }
  }
  cv::Mat target = fill_region.empty() ? cv::Mat(depth_m.size(), CV_8UC1, cv::Scalar(255)) : fill_region;
  cv::Mat originally_valid = known > 0.f;
  cv::Mat weighted, weight, value;
  for (int it = 0; it < params_.max_iterations; ++it) {
    cv::Mat missing = (known <= 0.f) & target;
    if (cv::countNonZero(missing) == 0) break;
    cv::ximgproc::jointBilateralFilter(guide, depth.mul(known), weighted, params_.diameter, params_.sigma_color,
                                       params_.sigma_space);
    cv::ximgproc::jointBilateralFilter(guide, known, weight, params_.diameter, params_.sigma_color,
                                       params_.sigma_space);
    cv::divide(weighted, weight, value);
    cv::Mat reached = missing & (weight > 1e-6f);
    if (cv::countNonZero(reached) == 0) break;
    if (it == 0 && params_.smooth_valid) value.copyTo(depth, originally_valid & (weight > 1e-6f));
    value.copyTo(depth, reached);
    known.setTo(1.f, reached);
  }
  filled.create(depth_m.size(), CV_32FC1);
  filled.setTo(std::numeric_limits<float>::quiet_NaN());
  depth.copyTo(filled, known > 0.f);
}

}  // namespace kinect3d
