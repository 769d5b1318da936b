#include "kinect3d_denoise/normalized_canny.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace kinect3d {

namespace {

// OpenCV's Canny accepts precomputed CV_16S derivatives. They are scaled so the strongest gained
// gradient component stays below 32767 (no saturation, which would flatten maxima), and the
// thresholds are scaled by the same factor relative to the strongest ungained gradient.
constexpr double kFullScale = 32000.0;

double maxSquaredMagnitude(const cv::Mat& dx, const cv::Mat& dy) {
  double max_sq = 0.0;
  const int n = dx.cols * dx.channels();
  for (int v = 0; v < dx.rows; ++v) {
    const float* px = dx.ptr<float>(v);
    const float* py = dy.ptr<float>(v);
    for (int i = 0; i < n; ++i) max_sq = std::max(max_sq, double(px[i]) * px[i] + double(py[i]) * py[i]);
  }
  return max_sq;
}

}  // namespace

void normalizedCanny(const cv::Mat& image, const NormalizedCannyParams& params, cv::Mat& edges, const cv::Mat& gain) {
  CV_Assert(image.depth() == CV_32F && (image.channels() == 1 || image.channels() == 3));
  CV_Assert(gain.empty() || (gain.type() == CV_32FC1 && gain.size() == image.size()));
  cv::Mat smoothed = image;
  // A Gaussian with sigma 0.1 has a 1-tap kernel in OpenCV (identity); it is applied anyway so a
  // larger configured sigma behaves as expected.
  if (params.gaussian_sigma > 0.0) cv::GaussianBlur(image, smoothed, cv::Size(0, 0), params.gaussian_sigma);
  cv::Mat dx, dy;
  cv::Sobel(smoothed, dx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, dy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);

  // MATLAB's normalisation: thresholds are fractions of the maximum L2 gradient magnitude.
  const double max_magnitude = std::sqrt(maxSquaredMagnitude(dx, dy));
  edges.create(image.size(), CV_8UC1);
  if (max_magnitude <= 0.0) {
    edges.setTo(0);
    return;
  }
  const int channels = image.channels();
  if (!gain.empty()) {
    std::vector<cv::Mat> planes_x, planes_y;
    cv::split(dx, planes_x);
    cv::split(dy, planes_y);
    for (int c = 0; c < channels; ++c) {
      cv::multiply(planes_x[c], gain, planes_x[c]);
      cv::multiply(planes_y[c], gain, planes_y[c]);
    }
    cv::merge(planes_x, dx);
    cv::merge(planes_y, dy);
  }
  double max_component = 0.0;
  for (const cv::Mat* d : {&dx, &dy}) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(d->reshape(1), &lo, &hi);
    max_component = std::max({max_component, -lo, hi});
  }
  const double scale = kFullScale / max_component;
  cv::Mat dx16, dy16;
  dx.convertTo(dx16, CV_16S, scale);
  dy.convertTo(dy16, CV_16S, scale);
  const double unit = max_magnitude * scale;  // the ungained maximum magnitude in CV_16S units
  cv::Canny(dx16, dy16, edges, params.low_threshold * unit, params.high_threshold * unit, true);
}

}  // namespace kinect3d
