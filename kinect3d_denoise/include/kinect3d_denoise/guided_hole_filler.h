#pragma once
// Baseline: guided filtering with the colour image as guide (the thesis' "Guide" [21]), with
// OpenCV's ximgproc::guidedFilter. The guided filter needs a complete input, so holes are first
// filled by pull-push interpolation (BicubicHoleFiller), then the whole depth is filtered.
#include <opencv2/core.hpp>

namespace kinect3d {

struct GuidedHoleFillerParams {
  int radius = 4;            ///< Window radius (pixels).
  double eps = 1e-3;         ///< Regularisation, for the guide in [0, 1] per channel.
  bool smooth_valid = true;  ///< Also replace valid pixels by the filtered value.
};

class GuidedHoleFiller {
 public:
  GuidedHoleFiller() = default;
  explicit GuidedHoleFiller(const GuidedHoleFillerParams& params) : params_(params) {}
  const GuidedHoleFillerParams& params() const { return params_; }

  /// rgb: CV_8UC3; depth_m: CV_32FC1, NaN (or <= 0) = hole; fill_region: CV_8UC1 or empty.
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& filled,
               const cv::Mat& fill_region = cv::Mat()) const;

 private:
  GuidedHoleFillerParams params_;
};

}  // namespace kinect3d
