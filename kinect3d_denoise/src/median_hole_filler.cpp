#include "kinect3d_denoise/median_hole_filler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void MedianHoleFiller::compute(const cv::Mat& depth_m, cv::Mat& filled, const cv::Mat& fill_region) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("median hole filling: depth must be CV_32FC1");
  if (!fill_region.empty() && (fill_region.type() != CV_8UC1 || fill_region.size() != depth_m.size()))
    throw InputError("median hole filling: fill region must be CV_8UC1 of the depth image's size");
  if (params_.window < 3 || params_.window % 2 == 0) throw InputError("median hole filling: window must be odd >= 3");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int cols = depth_m.cols, rows = depth_m.rows, r = params_.window / 2;
  filled.create(depth_m.size(), CV_32FC1);
  std::vector<cv::Point> holes;
  for (int v = 0; v < rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* out = filled.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      const bool valid = std::isfinite(in[u]) && in[u] > 0.f;
      out[u] = valid ? in[u] : nan;
      if (!valid && (fill_region.empty() || fill_region.ptr<uint8_t>(v)[u])) holes.emplace_back(u, v);
    }
  }
  std::vector<float> values;
  std::vector<std::pair<cv::Point, float>> updates;
  for (int it = 0; it < params_.max_iterations && !holes.empty(); ++it) {
    updates.clear();
    std::vector<cv::Point> remaining;
    for (const cv::Point& h : holes) {
      values.clear();
      for (int y = std::max(0, h.y - r); y <= std::min(rows - 1, h.y + r); ++y) {
        const float* d = filled.ptr<float>(y);
        for (int x = std::max(0, h.x - r); x <= std::min(cols - 1, h.x + r); ++x)
          if (!std::isnan(d[x])) values.push_back(d[x]);
      }
      if (values.empty()) {
        remaining.push_back(h);
        continue;
      }
      auto mid = values.begin() + values.size() / 2;
      std::nth_element(values.begin(), mid, values.end());
      updates.emplace_back(h, *mid);
    }
    if (updates.empty()) break;
    for (const auto& [pt, z] : updates) filled.at<float>(pt) = z;
    holes.swap(remaining);
  }
}

}  // namespace kinect3d
