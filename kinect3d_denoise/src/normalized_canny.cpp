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

/// True when cv::GaussianBlur(sigma) of a float image would return it unchanged: the kernel
/// OpenCV builds for sigma (ksize = 2 * round(4 sigma) + 1 for float images) has off-centre weights
/// too small to move any float (sigma 0.1: e^-50 ~ 2e-22 of the centre's).
bool blurIsIdentity(double sigma) {
  const int ksize = cvRound(sigma * 4 * 2 + 1) | 1;
  if (ksize <= 1) return true;
  const cv::Mat k = cv::getGaussianKernel(ksize, sigma, CV_64F);
  const double centre = k.at<double>(ksize / 2);
  return (1.0 - centre) < 1e-12;
}

/// The CV_16S derivatives Canny is given, from derivatives dx, dy of element type T (float, or
/// int16_t from an 8-bit image), and the ungained maximum magnitude in their units (*unit); false
/// when the image is flat.
template <class T>
bool scaledDerivatives(const cv::Mat& dx, const cv::Mat& dy, const cv::Mat& gain, cv::Mat& dx16, cv::Mat& dy16,
                       double* unit) {
  // One pass for both maxima: MATLAB's normalisation (thresholds are fractions of the maximum
  // ungained L2 gradient magnitude, over every channel) and the largest gained component (the
  // 16-bit scale). The gained component is the float product dx * gain, as the conversion uses.
  const int channels = dx.channels(), cols = dx.cols;
  double max_sq = 0.0;
  float max_component = 0.f;
  for (int v = 0; v < dx.rows; ++v) {
    const T* px = dx.ptr<T>(v);
    const T* py = dy.ptr<T>(v);
    const float* g = gain.empty() ? nullptr : gain.ptr<float>(v);
    const int n = cols * channels;
    double row_sq = 0.0;
    for (int i = 0; i < n; ++i) {
      const double sq = double(px[i]) * px[i] + double(py[i]) * py[i];
      row_sq = sq > row_sq ? sq : row_sq;
    }
    max_sq = std::max(max_sq, row_sq);
    float row_component = 0.f;
    if (!g) {
      for (int i = 0; i < n; ++i) {
        const float a = std::abs(float(px[i])), c = std::abs(float(py[i]));
        row_component = a > row_component ? a : row_component;
        row_component = c > row_component ? c : row_component;
      }
    } else {
      for (int u = 0, i = 0; u < cols; ++u)
        for (int c = 0; c < channels; ++c, ++i) {
          const float a = std::abs(float(px[i]) * g[u]), d = std::abs(float(py[i]) * g[u]);
          row_component = a > row_component ? a : row_component;
          row_component = d > row_component ? d : row_component;
        }
    }
    max_component = std::max(max_component, row_component);
  }
  const double max_magnitude = std::sqrt(max_sq);
  if (max_magnitude <= 0.0) return false;
  const double scale = kFullScale / max_component;
  const float alpha = static_cast<float>(scale);  // convertTo's float path
  // CV_16S derivatives of one channel: with several, the one of the largest squared magnitude at
  // each pixel (the first on ties), which is what cv::Canny does with multi-channel derivatives
  // (L2); picking it here lets Canny run on one channel.
  dx16.create(dx.size(), CV_16SC1);
  dy16.create(dx.size(), CV_16SC1);
  if (channels == 1 && gain.empty()) {
    // OpenCV's own conversion: the same float product and rounding as below, vectorised.
    dx.convertTo(dx16, CV_16S, alpha);
    dy.convertTo(dy16, CV_16S, alpha);
  }
  for (int v = 0; v < dx.rows && !(channels == 1 && gain.empty()); ++v) {
    const T* px = dx.ptr<T>(v);
    const T* py = dy.ptr<T>(v);
    const float* g = gain.empty() ? nullptr : gain.ptr<float>(v);
    int16_t* qx = dx16.ptr<int16_t>(v);
    int16_t* qy = dy16.ptr<int16_t>(v);
    for (int u = 0; u < cols; ++u, px += channels, py += channels) {
      // The gain is one per pixel, so the channel of the largest gained magnitude is the channel of
      // the largest raw one: pick it on the raw derivatives, convert only that one.
      int best = 0;
      double best_sq = double(px[0]) * px[0] + double(py[0]) * py[0];
      for (int c = 1; c < channels; ++c) {
        const double sq = double(px[c]) * px[c] + double(py[c]) * py[c];
        if (sq > best_sq) best_sq = sq, best = c;
      }
      const float gx = g ? float(px[best]) * g[u] : float(px[best]), gy = g ? float(py[best]) * g[u] : float(py[best]);
      qx[u] = cv::saturate_cast<int16_t>(gx * alpha);
      qy[u] = cv::saturate_cast<int16_t>(gy * alpha);
    }
  }
  *unit = max_magnitude * scale;  // the ungained maximum magnitude in CV_16S units
  return true;
}

}  // namespace

void normalizedCanny(const cv::Mat& image, const NormalizedCannyParams& params, cv::Mat& edges, const cv::Mat& gain,
                     NormalizedCannyBuffers* buffers) {
  CV_Assert((image.depth() == CV_32F || image.depth() == CV_8U) && (image.channels() == 1 || image.channels() == 3));
  CV_Assert(gain.empty() || (gain.type() == CV_32FC1 && gain.size() == image.size()));
  NormalizedCannyBuffers local;
  NormalizedCannyBuffers& b = buffers ? *buffers : local;
  // The thesis' sigma of 0.1 is (numerically) no smoothing at all: skip the copy it would cost.
  const bool blur = params.gaussian_sigma > 0.0 && !blurIsIdentity(params.gaussian_sigma);
  bool ok = false;
  double unit = 0.0;
  if (image.depth() == CV_8U && !blur) {
    // 8-bit input: exact integer derivatives (the float ones of the image scaled to [0, 1], times
    // 255, without their rounding); the thresholds are relative, so the scale does not matter.
    cv::Sobel(image, b.dx, CV_16S, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(image, b.dy, CV_16S, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    ok = scaledDerivatives<int16_t>(b.dx, b.dy, gain, b.dx16, b.dy16, &unit);
  } else {
    const cv::Mat* smoothed = &image;
    if (image.depth() == CV_8U) {
      image.convertTo(b.smoothed, CV_32F, 1.0 / 255.0);
      smoothed = &b.smoothed;
    }
    if (blur) {
      cv::GaussianBlur(*smoothed, b.smoothed, cv::Size(0, 0), params.gaussian_sigma);
      smoothed = &b.smoothed;
    }
    cv::Sobel(*smoothed, b.dx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(*smoothed, b.dy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    ok = scaledDerivatives<float>(b.dx, b.dy, gain, b.dx16, b.dy16, &unit);
  }
  edges.create(image.size(), CV_8UC1);
  if (!ok) {
    edges.setTo(0);
    return;
  }
  cv::Canny(b.dx16, b.dy16, edges, params.low_threshold * unit, params.high_threshold * unit, true);
}

}  // namespace kinect3d
