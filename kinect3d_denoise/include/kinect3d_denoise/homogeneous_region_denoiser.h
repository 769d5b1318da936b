#pragma once
// Denoising of the valid depth pixels (thesis 4.4: the method "fills the holes and denoises"):
// each valid pixel becomes the trilateral mean of Eq. 4.8 over its small window, so random noise
// is averaged within homogeneous regions while the edge kernel f_r (Eq. 4.9) keeps pixels from
// the other side of a clean depth edge out of the mean: object boundaries do not move.
#include <opencv2/core.hpp>

#include "kinect3d_denoise/scratch.h"
#include "kinect3d_denoise/trilateral_kernel.h"

namespace kinect3d {

struct HomogeneousRegionDenoiserParams {
  TrilateralKernelParams kernel;  ///< sigma_d = 1, epsilon = 0.1, as for hole filling.
  int window = 3;  ///< n of the mean (odd; 1 disables). 3 measured as good as 5 on Middlebury at 1/3 the work.
};

class HomogeneousRegionDenoiser {
 public:
  HomogeneousRegionDenoiser() = default;
  explicit HomogeneousRegionDenoiser(const HomogeneousRegionDenoiserParams& params) : params_(params) {}
  void setParams(const HomogeneousRegionDenoiserParams& params) { params_ = params; }
  const HomogeneousRegionDenoiserParams& params() const { return params_; }

  /// rgb: CV_8UC3 or empty; depth_m: CV_32FC1, NaN = hole (holes stay NaN and are never used);
  /// edges: CV_8UC1 clean depth edges E or empty. denoised: CV_32FC1 (may be depth_m itself; its
  /// buffer is written into when it has the right size and type, as OpenCV outputs are).
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& edges, cv::Mat& denoised) const;

 private:
  struct Buffers;
  HomogeneousRegionDenoiserParams params_;
  Scratch<Buffers> buffers_;
};

}  // namespace kinect3d
