#include "kinect3d_denoise/bicubic_hole_filler.h"

#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void BicubicHoleFiller::compute(const cv::Mat& depth_m, cv::Mat& filled, const cv::Mat& fill_region) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("bicubic hole filling: depth must be CV_32FC1");
  if (!fill_region.empty() && (fill_region.type() != CV_8UC1 || fill_region.size() != depth_m.size()))
    throw InputError("bicubic hole filling: fill region must be CV_8UC1 of the depth image's size");
  // Level 0: depth with holes as 0 and the known mask as weight.
  std::vector<cv::Mat> depth_levels(1), weight_levels(1);
  depth_levels[0].create(depth_m.size(), CV_32FC1);
  weight_levels[0].create(depth_m.size(), CV_32FC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* d = depth_levels[0].ptr<float>(v);
    float* w = weight_levels[0].ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const bool valid = std::isfinite(in[u]) && in[u] > 0.f;
      d[u] = valid ? in[u] : 0.f;
      w[u] = valid ? 1.f : 0.f;
    }
  }
  filled.create(depth_m.size(), CV_32FC1);
  if (cv::countNonZero(weight_levels[0]) == 0) {
    filled.setTo(std::numeric_limits<float>::quiet_NaN());
    return;
  }
  // Pull: weighted 2x2 means (INTER_AREA halves by box averaging) until nothing is missing.
  while (static_cast<int>(depth_levels.size()) < params_.max_levels &&
         cv::countNonZero(weight_levels.back()) < weight_levels.back().total()) {
    const cv::Mat& d = depth_levels.back();
    const cv::Mat& w = weight_levels.back();
    if (d.cols == 1 && d.rows == 1) break;
    const cv::Size half((d.cols + 1) / 2, (d.rows + 1) / 2);
    cv::Mat dw, d_half, w_half;
    cv::resize(d.mul(w), dw, half, 0, 0, cv::INTER_AREA);
    cv::resize(w, w_half, half, 0, 0, cv::INTER_AREA);
    cv::divide(dw, w_half, d_half);
    d_half.setTo(0.f, w_half <= 0.f);
    cv::Mat known = w_half > 0.f;
    known.convertTo(w_half, CV_32F, 1.0 / 255.0);
    depth_levels.push_back(d_half);
    weight_levels.push_back(w_half);
  }
  // Push: fill each level's holes from the bicubically upsampled level above.
  for (int level = static_cast<int>(depth_levels.size()) - 2; level >= 0; --level) {
    cv::Mat up;
    cv::resize(depth_levels[level + 1], up, depth_levels[level].size(), 0, 0, cv::INTER_CUBIC);
    cv::Mat missing = weight_levels[level] <= 0.f;
    up.copyTo(depth_levels[level], missing);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* w = weight_levels[0].ptr<float>(v);
    const float* d = depth_levels[0].ptr<float>(v);
    float* out = filled.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const bool in_region = fill_region.empty() || fill_region.ptr<uint8_t>(v)[u];
      out[u] = (w[u] > 0.f || in_region) ? d[u] : nan;
    }
  }
}

}  // namespace kinect3d
