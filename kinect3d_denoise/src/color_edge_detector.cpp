#include "kinect3d_denoise/color_edge_detector.h"

#include <algorithm>
#include <array>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

/// Sum over channels of the per-channel variance, from running sums.
struct ColorMoments {
  double n = 0;
  std::array<double, 3> sum{0, 0, 0};
  std::array<double, 3> sum_sq{0, 0, 0};
  void add(const cv::Vec3f& c) {
    n += 1;
    for (int k = 0; k < 3; ++k) {
      sum[k] += c[k];
      sum_sq[k] += double(c[k]) * c[k];
    }
  }
  double variance() const {
    if (n < 2) return 0.0;
    double var = 0;
    for (int k = 0; k < 3; ++k) var += std::max(0.0, sum_sq[k] / n - (sum[k] / n) * (sum[k] / n));
    return var;
  }
};

}  // namespace

struct ColorEdgeDetector::Buffers {
  cv::Mat regions, labels, gain;
  NormalizedCannyBuffers canny;
  std::vector<ColorMoments> moments;
  std::vector<float> region_gain;
};

void ColorEdgeDetector::compute(const cv::Mat& rgb, const cv::Mat& holes, cv::Mat& edges) const {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw InputError("colour edges: colour image must be CV_8UC3");
  if (!holes.empty() && (holes.type() != CV_8UC1 || holes.size() != rgb.size()))
    throw InputError("colour edges: hole mask must be CV_8UC1 of the colour image's size");
  Buffers& b = buffers_.get();
  // Colours in [0, 1] as rgb.convertTo(CV_32F, 1 / 255) gives them (a float product per value).
  float unit_color[256];
  const float to_unit = static_cast<float>(1.0 / 255.0);
  for (int k = 0; k < 256; ++k) unit_color[k] = float(k) * to_unit;

  cv::Mat gain;  // empty: no adaptive threshold
  if (params_.adaptive_in_holes && !holes.empty() && cv::countNonZero(holes) > 0) {
    // 4.2.1: "a threshold value proportional to the variance of the pixel color values inside
    // the hole region". Each connected hole region (dilated so its rim counts) gets its own
    // threshold scale; it is applied as a gain on the gradient so one Canny pass does all regions.
    cv::Mat regions = holes;
    if (params_.hole_region_dilation > 1) {
      regions = b.regions;
      cv::dilate(holes, regions,
                 cv::getStructuringElement(cv::MORPH_RECT,
                                           cv::Size(params_.hole_region_dilation, params_.hole_region_dilation)));
      b.regions = regions;
    }
    cv::Mat& labels = b.labels;
    const int count = cv::connectedComponents(regions, labels, 8, CV_32S);
    std::vector<ColorMoments>& moments = b.moments;
    moments.assign(count, ColorMoments());
    ColorMoments image_moments;
    for (int v = 0; v < rgb.rows; ++v) {
      const cv::Vec3b* c = rgb.ptr<cv::Vec3b>(v);
      const int* l = labels.ptr<int>(v);
      for (int u = 0; u < rgb.cols; ++u) {
        const cv::Vec3f cu(unit_color[c[u][0]], unit_color[c[u][1]], unit_color[c[u][2]]);
        image_moments.add(cu);
        if (l[u] > 0) moments[l[u]].add(cu);
      }
    }
    const double image_var = image_moments.variance();
    std::vector<float>& region_gain = b.region_gain;
    region_gain.assign(count, 1.f);
    for (int r = 1; r < count; ++r) {
      double scale = image_var > 0 ? params_.variance_scale * moments[r].variance() / image_var : 1.0;
      scale = std::clamp(scale, params_.min_threshold_scale, 1.0);
      region_gain[r] = static_cast<float>(1.0 / scale);
    }
    b.gain.create(rgb.size(), CV_32FC1);
    gain = b.gain;
    for (int v = 0; v < rgb.rows; ++v) {
      const int* l = labels.ptr<int>(v);
      float* g = gain.ptr<float>(v);
      for (int u = 0; u < rgb.cols; ++u) g[u] = region_gain[l[u]];
    }
  }
  normalizedCanny(rgb, params_.canny, edges, gain, &b.canny);  // exact integer gradients of the 8-bit image
}

}  // namespace kinect3d
