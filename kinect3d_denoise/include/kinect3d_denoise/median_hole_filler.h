#pragma once
// Baseline: median hole filling. Each pass sets every hole pixel that has known pixels in its
// window to their median (computed from the previous pass, so holes close from the rim inward),
// until no hole with a known neighbour is left.
#include <opencv2/core.hpp>

namespace kinect3d {

struct MedianHoleFillerParams {
  int window = 5;            ///< Side of the square window (odd).
  int max_iterations = 500;  ///< Bound on the passes (each closes ~window/2 pixels of a hole's rim).
};

class MedianHoleFiller {
 public:
  MedianHoleFiller() = default;
  explicit MedianHoleFiller(const MedianHoleFillerParams& params) : params_(params) {}
  const MedianHoleFillerParams& params() const { return params_; }

  /// depth_m: CV_32FC1, NaN (or <= 0) = hole; fill_region: CV_8UC1 (non-zero = fill here) or empty.
  /// filled: CV_32FC1, valid pixels unchanged. cv::medianBlur cannot skip holes, hence by hand.
  void compute(const cv::Mat& depth_m, cv::Mat& filled, const cv::Mat& fill_region = cv::Mat()) const;

 private:
  MedianHoleFillerParams params_;
};

}  // namespace kinect3d
