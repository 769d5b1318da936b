#include "kinect3d_denoise/noisy_depth_edge_detector.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

struct NoisyDepthEdgeDetector::Buffers {
  cv::Mat depth, filtered;
  NormalizedCannyBuffers canny;
};

void NoisyDepthEdgeDetector::compute(const cv::Mat& depth_m, cv::Mat& edges) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("noisy depth edges: depth must be CV_32FC1");
  if (params_.median_size != 3 && params_.median_size != 5 && params_.median_size != 1)
    throw InputError("noisy depth edges: median_size must be 1, 3 or 5 (OpenCV's float median)");
  // Holes are 0 here, as in the raw sensor image: the false edges they cause around their
  // perimeter are what Eq. 4.1 and the plane test recognise later.
  Buffers& b = buffers_.get();
  cv::Mat& depth = b.depth;
  depth.create(depth_m.size(), CV_32FC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* out = depth.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) out[u] = (std::isfinite(in[u]) && in[u] > 0.f) ? in[u] : 0.f;
  }
  cv::Mat filtered = depth;
  if (params_.median_size > 1) {
    cv::medianBlur(depth, b.filtered, params_.median_size);
    filtered = b.filtered;
  }
  normalizedCanny(filtered, params_.canny, edges, cv::Mat(), &b.canny);
}

}  // namespace kinect3d
