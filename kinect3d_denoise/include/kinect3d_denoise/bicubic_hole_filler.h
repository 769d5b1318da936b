#pragma once
// Baseline: bicubic interpolation of holes (the thesis' "Bicubic", Table 4-1). Scattered holes have
// no regular grid to interpolate on, so this is pull-push: the depth is averaged down a pyramid
// (known pixels only) until a level has no holes, then each level's holes are filled from the level
// above upsampled bicubically (cv::resize INTER_CUBIC).
#include <opencv2/core.hpp>

namespace kinect3d {

struct BicubicHoleFillerParams {
  int max_levels = 16;  ///< Pyramid depth bound.
};

class BicubicHoleFiller {
 public:
  BicubicHoleFiller() = default;
  explicit BicubicHoleFiller(const BicubicHoleFillerParams& params) : params_(params) {}
  const BicubicHoleFillerParams& params() const { return params_; }

  /// depth_m: CV_32FC1, NaN (or <= 0) = hole; fill_region: CV_8UC1 or empty. Valid pixels unchanged.
  void compute(const cv::Mat& depth_m, cv::Mat& filled, const cv::Mat& fill_region = cv::Mat()) const;

 private:
  BicubicHoleFillerParams params_;
};

}  // namespace kinect3d
