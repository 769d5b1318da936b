#pragma once
// Baseline: joint bilateral filtering guided by the colour image (the thesis' "JBF" [32]), as
// normalised convolution so holes carry no weight: D = JBF(C, D * M) / JBF(C, M), M the known mask,
// with OpenCV's ximgproc::jointBilateralFilter. Repeated on the remaining holes until all are filled.
#include <opencv2/core.hpp>

namespace kinect3d {

struct JointBilateralHoleFillerParams {
  int diameter = 9;           ///< Filter diameter (pixels).
  double sigma_color = 20.0;  ///< Range sigma on the colour guide, 8-bit units.
  double sigma_space = 3.0;   ///< Spatial sigma (pixels).
  bool smooth_valid = true;   ///< Also replace valid pixels by the filtered value (the filter denoises).
  int max_iterations = 200;   ///< Passes over the remaining holes.
};

class JointBilateralHoleFiller {
 public:
  JointBilateralHoleFiller() = default;
  explicit JointBilateralHoleFiller(const JointBilateralHoleFillerParams& params) : params_(params) {}
  const JointBilateralHoleFillerParams& params() const { return params_; }

  /// rgb: CV_8UC3; depth_m: CV_32FC1, NaN (or <= 0) = hole; fill_region: CV_8UC1 or empty.
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& filled,
               const cv::Mat& fill_region = cv::Mat()) const;

 private:
  JointBilateralHoleFillerParams params_;
};

}  // namespace kinect3d
