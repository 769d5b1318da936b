#include "kinect3d_denoise/depth_metrics.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

inline bool valid(float z) { return std::isfinite(z) && z > 0.f; }

cv::Mat holesAsZero(const cv::Mat& depth) {
  cv::Mat out(depth.size(), CV_64FC1);
  for (int v = 0; v < depth.rows; ++v) {
    const float* in = depth.ptr<float>(v);
    double* o = out.ptr<double>(v);
    for (int u = 0; u < depth.cols; ++u) o[u] = valid(in[u]) ? in[u] : 0.0;
  }
  return out;
}

}  // namespace

double holeMeanAbsoluteError(const cv::Mat& recovered, const cv::Mat& truth, const cv::Mat& degraded,
                             const cv::Mat& region, int* pixels) {
  for (const cv::Mat* m : {&recovered, &truth, &degraded})
    if (m->type() != CV_32FC1 || m->size() != truth.size())
      throw InputError("MAE: depth images must be CV_32FC1 of one size");
  if (!region.empty() && (region.type() != CV_8UC1 || region.size() != truth.size()))
    throw InputError("MAE: region must be CV_8UC1 of the depth images' size");
  double sum = 0;
  int n = 0;
  for (int v = 0; v < truth.rows; ++v) {
    const float* r = recovered.ptr<float>(v);
    const float* t = truth.ptr<float>(v);
    const float* d = degraded.ptr<float>(v);
    const uint8_t* m = region.empty() ? nullptr : region.ptr<uint8_t>(v);
    for (int u = 0; u < truth.cols; ++u) {
      if (valid(d[u]) || !valid(t[u]) || (m && !m[u])) continue;  // D_syn = 0, D_gt != 0 (, J' = 1)
      sum += std::abs((valid(r[u]) ? r[u] : 0.0) - t[u]);
      ++n;
    }
  }
  if (pixels) *pixels = n;
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

double structuralSimilarity(const cv::Mat& a, const cv::Mat& b, double dynamic_range) {
  if (a.type() != CV_32FC1 || b.type() != CV_32FC1 || a.size() != b.size())
    throw InputError("SSIM: images must be CV_32FC1 of one size");
  const double c1 = std::pow(0.01 * dynamic_range, 2), c2 = std::pow(0.03 * dynamic_range, 2);
  const cv::Mat x = holesAsZero(a), y = holesAsZero(b);
  auto blur = [](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat mx2 = mx.mul(mx), my2 = my.mul(my), mxy = mx.mul(my);
  const cv::Mat sx2 = blur(x.mul(x)) - mx2, sy2 = blur(y.mul(y)) - my2, sxy = blur(x.mul(y)) - mxy;
  cv::Mat num = (2 * mxy + c1).mul(2 * sxy + c2);
  cv::Mat den = (mx2 + my2 + c1).mul(sx2 + sy2 + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return cv::mean(map)[0];
}

}  // namespace kinect3d
