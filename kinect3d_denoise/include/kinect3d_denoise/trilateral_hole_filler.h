#pragma once
// Depth hole filling with the edge- and colour-aware adaptive trilateral filter (thesis 4.2.4,
// Algorithm 4.1): holes are filled from their perimeter inward in the order of the fraction of
// known pixels around them, each with the smallest window n = 7, 9, ... that is >= 80% known,
// using only known pixels on the same side of the clean depth edges E and of similar colour.
#include <opencv2/core.hpp>

#include "kinect3d_denoise/scratch.h"
#include "kinect3d_denoise/trilateral_kernel.h"

namespace kinect3d {

struct TrilateralHoleFillerParams {
  TrilateralKernelParams kernel;    ///< sigma_d = 1, epsilon = 0.1 (Eqs. 4.8, 4.10).
  int initial_window = 7;           ///< Initial n of Algorithm 4.1 (odd).
  int window_step = 2;              ///< n <- n + 2 while the window is less than ...
  double min_known_fraction = 0.8;  ///< ... this fraction known (non-hole or already filled).
  /// Largest n (odd). The thesis grows n without bound; past this the pixel is filled with what the
  /// window holds, which bounds the work per pixel (a straight hole border needs n ~ 5x the hole's
  /// width to reach 80%) while sigma_d = 1 makes pixels that far away weigh nothing anyway (a pixel
  /// 7 px off weighs e^-24 of one 1 px off).
  int max_window = 15;
};

class TrilateralHoleFiller {
 public:
  TrilateralHoleFiller() = default;
  explicit TrilateralHoleFiller(const TrilateralHoleFillerParams& params) : params_(params) {}
  void setParams(const TrilateralHoleFillerParams& params) { params_ = params; }
  const TrilateralHoleFillerParams& params() const { return params_; }

  /// rgb: CV_8UC3 (or empty: no colour kernel); depth_m: CV_32FC1, NaN (or <= 0) = hole;
  /// edges: CV_8UC1 clean depth edges E (or empty); fill_region: CV_8UC1, holes are filled only
  /// where it is non-zero (empty = everywhere). filled: CV_32FC1, NaN where nothing was filled.
  /// Known pixels outside fill_region still support the filter. Throws InputError on bad input.
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& edges, cv::Mat& filled,
               const cv::Mat& fill_region = cv::Mat()) const;

 private:
  struct Buffers;
  TrilateralHoleFillerParams params_;
  Scratch<Buffers> buffers_;  ///< Algorithm 4.1's bookkeeping and the kernel, reused across calls
};

}  // namespace kinect3d
