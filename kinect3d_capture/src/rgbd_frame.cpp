#include "kinect3d_capture/rgbd_frame.h"

#include <cmath>
#include <limits>

#include "kinect3d_capture/error.h"

namespace kinect3d {

CameraIntrinsics CameraIntrinsics::scaled(double factor) const {
  CameraIntrinsics s = *this;
  s.width = static_cast<int>(std::lround(width * factor));
  s.height = static_cast<int>(std::lround(height * factor));
  s.fx = fx * factor;
  s.fy = fy * factor;
  s.cx = (cx + 0.5) * factor - 0.5;
  s.cy = (cy + 0.5) * factor - 0.5;
  return s;
}

CameraIntrinsics CameraIntrinsics::kinect1() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.distortion.assign(5, 0.0);
  k.camera_name = "kinect1";
  return k;
}

CameraIntrinsics CameraIntrinsics::kinect2() {
  CameraIntrinsics k;
  k.width = 512;
  k.height = 424;
  k.fx = k.fy = 365.0;
  k.cx = 255.5;
  k.cy = 211.5;
  k.distortion.assign(5, 0.0);
  k.camera_name = "kinect2";
  return k;
}

void RGBDFrame::validate(const std::string& what) const {
  if (depth.empty()) throw InputError(what + ": depth image is empty");
  if (depth.type() != CV_32FC1) throw InputError(what + ": internal depth must be 32FC1 metres");
  if (!rgb.empty()) {
    if (rgb.type() != CV_8UC3) throw InputError(what + ": colour image must be 8-bit, 3 channels");
    if (rgb.size() != depth.size()) {
      throw InputError(what + ": colour is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                       " but depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                       " (images must be registered to one pixel grid)");
    }
  }
  if (!mask.empty()) {
    if (mask.type() != CV_8UC1) throw InputError(what + ": mask must be mono8");
    if (mask.size() != depth.size()) throw InputError(what + ": mask size differs from depth size");
  }
  if (!intrinsics.valid()) throw InputError(what + ": camera intrinsics missing or invalid (fx, fy must be > 0)");
  if (intrinsics.width != depth.cols || intrinsics.height != depth.rows) {
    throw InputError(what + ": camera_info is " + std::to_string(intrinsics.width) + "x" +
                     std::to_string(intrinsics.height) + " but depth is " + std::to_string(depth.cols) + "x" +
                     std::to_string(depth.rows));
  }
}

double holeFraction(const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32FC1);
  if (depth_m.empty()) return 1.0;
  size_t holes = 0;
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) holes += !(d[u] > 0.f);  // NaN compares false
  }
  return static_cast<double>(holes) / depth_m.total();
}

void depthRange(const cv::Mat& depth_m, double* min_m, double* max_m) {
  CV_Assert(depth_m.type() == CV_32FC1);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      if (!(d[u] > 0.f)) continue;
      lo = std::min<double>(lo, d[u]);
      hi = std::max<double>(hi, d[u]);
    }
  }
  if (hi < lo) lo = hi = std::numeric_limits<double>::quiet_NaN();
  *min_m = lo;
  *max_m = hi;
}

}  // namespace kinect3d
