#include "kinect3d_capture/depth_conversion.h"

#include <cmath>
#include <limits>

#include "kinect3d_capture/error.h"

namespace kinect3d {

cv::Mat depthFromUint16(const cv::Mat& depth_u16, double units_per_metre) {
  CV_Assert(depth_u16.type() == CV_16UC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float scale = static_cast<float>(1.0 / units_per_metre);
  cv::Mat out(depth_u16.size(), CV_32FC1);
  for (int v = 0; v < depth_u16.rows; ++v) {
    const uint16_t* in = depth_u16.ptr<uint16_t>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < depth_u16.cols; ++u) o[u] = in[u] == 0 ? nan : in[u] * scale;
  }
  return out;
}

cv::Mat depthFromFloatMetres(const cv::Mat& depth_f32) {
  CV_Assert(depth_f32.type() == CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat out(depth_f32.size(), CV_32FC1);
  for (int v = 0; v < depth_f32.rows; ++v) {
    const float* in = depth_f32.ptr<float>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < depth_f32.cols; ++u) o[u] = (std::isfinite(in[u]) && in[u] > 0.f) ? in[u] : nan;
  }
  return out;
}

cv::Mat depthToMetres(const cv::Mat& depth, const std::string& what) {
  if (depth.empty()) throw InputError(what + ": depth image is empty");
  if (depth.channels() != 1) throw InputError(what + ": depth must have one channel");
  switch (depth.depth()) {
    case CV_16U:
      return depthFromUint16(depth, 1000.0);
    case CV_32F:
      return depthFromFloatMetres(depth);
    case CV_8U: {
      cv::Mat f;
      depth.convertTo(f, CV_32F);
      return depthFromFloatMetres(f);
    }
    default:
      throw InputError(what + ": unsupported depth type (expected 16UC1 mm, 32FC1 m or 8UC1)");
  }
}

cv::Mat depthToUint16(const cv::Mat& depth_m, double units_per_metre) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat out(depth_m.size(), CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    uint16_t* o = out.ptr<uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double units = std::isfinite(in[u]) ? std::round(in[u] * units_per_metre) : 0.0;
      o[u] = (units > 0.0 && units <= 65535.0) ? static_cast<uint16_t>(units) : 0;
    }
  }
  return out;
}

cv::Mat depthFromStored(const cv::Mat& stored, double units_per_metre, const std::string& what) {
  if (!stored.empty() && stored.type() == CV_16UC1) return depthFromUint16(stored, units_per_metre);
  return depthToMetres(stored, what);
}

cv::Mat depthToStored(const cv::Mat& depth_m, int stored_depth, double units_per_metre) {
  switch (stored_depth) {
    case CV_8U: {
      cv::Mat grey;
      depthToUint16(depth_m, 1.0).convertTo(grey, CV_8U);  // saturates
      return grey;
    }
    case CV_16U:
      return depthToUint16(depth_m, units_per_metre);
    case CV_32F:
      return depth_m.clone();
    default:
      throw InputError("depth: cannot store depth as OpenCV depth type " + std::to_string(stored_depth));
  }
}

}  // namespace kinect3d
