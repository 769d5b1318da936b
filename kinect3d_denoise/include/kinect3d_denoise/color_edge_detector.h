#pragma once
// Colour edges (thesis section 4.2.1): Canny on the colour image with almost no smoothing and low
// hysteresis thresholds, so every possible boundary is found (texture edges are removed later by
// the depth image), and with the threshold lowered inside each depth hole region in proportion to
// that region's colour variance, so faint edges between similar colours are found where the depth
// image cannot help.
#include <opencv2/core.hpp>

#include "kinect3d_denoise/normalized_canny.h"
#include "kinect3d_denoise/scratch.h"

namespace kinect3d {

struct ColorEdgeParams {
  NormalizedCannyParams canny;  ///< sigma 0.1, thresholds 0.01 / 0.1 (4.2.1).
  /// Adaptive in-hole threshold: inside a hole region R both thresholds are multiplied by
  /// clamp(variance_scale * var(C in R) / var(C in the image), min_threshold_scale, 1), i.e. they are
  /// proportional to the region's colour variance (C in [0,1] per channel, variance summed over
  /// channels), never above the global ones and never below min_threshold_scale of them (camera noise).
  bool adaptive_in_holes = true;
  double variance_scale = 1.0;
  double min_threshold_scale = 0.05;
  int hole_region_dilation = 3;  ///< Hole regions are dilated by this square so edges on their rim count.
};

class ColorEdgeDetector {
 public:
  ColorEdgeDetector() = default;
  explicit ColorEdgeDetector(const ColorEdgeParams& params) : params_(params) {}
  void setParams(const ColorEdgeParams& params) { params_ = params; }
  const ColorEdgeParams& params() const { return params_; }

  /// rgb: CV_8UC3. holes: CV_8UC1 (non-zero = depth hole) of the same size, or empty for no adaptive
  /// threshold. edges: CV_8UC1, 255 = edge.
  void compute(const cv::Mat& rgb, const cv::Mat& holes, cv::Mat& edges) const;

 private:
  struct Buffers;
  ColorEdgeParams params_;
  Scratch<Buffers> buffers_;
};

}  // namespace kinect3d
