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

}  // namespace

void normalizedCanny(const cv::Mat& image, const NormalizedCannyParams& params, cv::Mat& edges, const cv::Mat& gain,
                     NormalizedCannyBuffers* buffers) {
  CV_Assert(image.depth() == CV_32F && (image.channels() == 1 || image.channels() == 3));
  CV_Assert(gain.empty() || (gain.type() == CV_32FC1 && gain.size() == image.size()));
  NormalizedCannyBuffers local;
  NormalizedCannyBuffers& b = buffers ? *buffers : local;
  const cv::Mat* smoothed = &image;
  // The thesis' sigma of 0.1 is (numerically) no smoothing at all: skip the copy it would cost.
  if (params.gaussian_sigma > 0.0 && !blurIsIdentity(params.gaussian_sigma)) {
    cv::GaussianBlur(image, b.smoothed, cv::Size(0, 0), params.gaussian_sigma);
    smoothed = &b.smoothed;
  }
  cv::Sobel(*smoothed, b.dx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(*smoothed, b.dy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);

  // One pass for both maxima: MATLAB's normalisation (thresholds are fractions of the maximum
  // ungained L2 gradient magnitude, over every channel) and the largest gained component (the
  // 16-bit scale). The gained component is the float product dx * gain, as the conversion uses.
  const int channels = image.channels(), cols = image.cols;
  double max_sq = 0.0;
  float max_component = 0.f;
  for (int v = 0; v < image.rows; ++v) {
    const float* px = b.dx.ptr<float>(v);
    const float* py = b.dy.ptr<float>(v);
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
        const float a = std::abs(px[i]), c = std::abs(py[i]);
        row_component = a > row_component ? a : row_component;
        row_component = c > row_component ? c : row_component;
      }
    } else {
      for (int u = 0, i = 0; u < cols; ++u)
        for (int c = 0; c < channels; ++c, ++i) {
          const float a = std::abs(px[i] * g[u]), d = std::abs(py[i] * g[u]);
          row_component = a > row_component ? a : row_component;
          row_component = d > row_component ? d : row_component;
        }
    }
    max_component = std::max(max_component, row_component);
  }
  const double max_magnitude = std::sqrt(max_sq);
  edges.create(image.size(), CV_8UC1);
  if (max_magnitude <= 0.0) {
    edges.setTo(0);
    return;
  }
  const double scale = kFullScale / max_component;
  const float alpha = static_cast<float>(scale);  // convertTo's float path
  // CV_16S derivatives of one channel: with several, the one of the largest squared magnitude at
  // each pixel (the first on ties), which is what cv::Canny does with multi-channel derivatives
  // (L2); picking it here lets Canny run on one channel.
  b.dx16.create(image.size(), CV_16SC1);
  b.dy16.create(image.size(), CV_16SC1);
  if (channels == 1 && gain.empty()) {
    // OpenCV's own conversion: the same float product and rounding as below, vectorised.
    b.dx.convertTo(b.dx16, CV_16S, alpha);
    b.dy.convertTo(b.dy16, CV_16S, alpha);
  }
  for (int v = 0; v < image.rows && !(channels == 1 && gain.empty()); ++v) {
    const float* px = b.dx.ptr<float>(v);
    const float* py = b.dy.ptr<float>(v);
    const float* g = gain.empty() ? nullptr : gain.ptr<float>(v);
    int16_t* qx = b.dx16.ptr<int16_t>(v);
    int16_t* qy = b.dy16.ptr<int16_t>(v);
    for (int u = 0; u < cols; ++u, px += channels, py += channels) {
      const float gu = g ? g[u] : 1.f;
      int best_sq = -1;
      for (int c = 0; c < channels; ++c) {
        const float gx = g ? px[c] * gu : px[c], gy = g ? py[c] * gu : py[c];
        const int16_t x = cv::saturate_cast<int16_t>(gx * alpha), y = cv::saturate_cast<int16_t>(gy * alpha);
        const int sq = int(x) * x + int(y) * y;
        if (sq > best_sq) {
          best_sq = sq;
          qx[u] = x;
          qy[u] = y;
        }
      }
    }
  }
  const double unit = max_magnitude * scale;  // the ungained maximum magnitude in CV_16S units
  cv::Canny(b.dx16, b.dy16, edges, params.low_threshold * unit, params.high_threshold * unit, true);
}

}  // namespace kinect3d
