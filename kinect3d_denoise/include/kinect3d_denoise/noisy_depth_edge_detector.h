#pragma once
// Noisy depth edges E_in (thesis section 4.2.2): a 5x5 median filter against small perturbations,
// then Canny with the colour edges' settings on the depth image with holes as 0, so E_in holds the
// object boundaries plus false edges around holes and noise (cleaned by DepthEdgeExtractor).
#include <opencv2/core.hpp>

#include "kinect3d_denoise/normalized_canny.h"
#include "kinect3d_denoise/scratch.h"

namespace kinect3d {

struct NoisyDepthEdgeParams {
  int median_size = 5;          ///< Median filter side (3 or 5 keep float precision in OpenCV).
  NormalizedCannyParams canny;  ///< sigma 0.1, thresholds 0.01 / 0.1.
};

class NoisyDepthEdgeDetector {
 public:
  NoisyDepthEdgeDetector() = default;
  explicit NoisyDepthEdgeDetector(const NoisyDepthEdgeParams& params) : params_(params) {}
  void setParams(const NoisyDepthEdgeParams& params) { params_ = params; }
  const NoisyDepthEdgeParams& params() const { return params_; }

  /// depth_m: CV_32FC1, NaN or <= 0 = hole. edges: CV_8UC1, 255 = edge.
  void compute(const cv::Mat& depth_m, cv::Mat& edges) const;

 private:
  struct Buffers;
  NoisyDepthEdgeParams params_;
  Scratch<Buffers> buffers_;
};

}  // namespace kinect3d
