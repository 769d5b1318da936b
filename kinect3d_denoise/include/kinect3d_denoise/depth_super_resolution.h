#pragma once
// Colour-guided depth super-resolution (thesis chapter 5): depth x2 (or x4) that keeps object
// boundaries sharp and averages the sensor noise away, colour x2 bicubic, intrinsics scaled.
//
// Method (kEdgeAwareWls): a robust weighted-least-squares solve on the high-resolution grid,
//
//   E(u) = sum_p c_p (u_p - d_p)^2 + lambda * sum_{p~q} w_pq (u_p - u_q - g_pq)^2
//
// with d the bicubic upsampled depth, c_p = 0 on holes, and
//   w_pq = exp(-|I_p - I_q| / color_sigma)            static guidance: the bicubic colour image
//        * exp(-(u_p - u_q)^2 / (2 depth_sigma^2))    dynamic guidance: the current depth estimate
//        * (0 on links into holes)
// minimised by iterative reweighting, i.e. the static/dynamic (SD) filter of
//   B. Ham, M. Cho, J. Ponce, "Robust guided image filtering using nonconvex potentials", TPAMI 2018,
// whose majorise-minimise steps are WLS problems, each solved with the separable fast global smoother of
//   D. Min, S. Choi, J. Lu, B. Ham, K. Sohn, M. N. Do, "Fast global image smoothing based on weighted
//   least squares", TIP 2014 (row and column tridiagonal solves, lambda decreasing over T passes).
// The last solve uses a smoothed slope field g (the estimate's gradients averaged along the same
// weights), so slanted surfaces are not flattened into terraces by the first-order prior.
// Finally, in a band around the clean depth edges E of the low-resolution image (thesis 4.2.3,
// DepthEdgeExtractor), each pixel takes the colour- and distance-weighted median of the solved depths
// around it (the weighted median of Min et al., "Depth video enhancement based on weighted mode
// filtering", TIP 2012, in its median form), so a pixel on a depth edge takes a depth from one side
// or the other and never an average of both: depth edges are not interpolated across.
//
// Why this fits: the dynamic term is what a colour-only WLS lacks (it blurs depth edges where
// foreground and background have similar colours, and copies texture into flat depth); the
// noise-adaptive depth_sigma (estimated from the input) makes it robust to the Kinect's noise
// without tuning per unit; a WLS averages far more samples than a local filter in smooth regions,
// which the 1.8 mm-step, sigma ~1-3 mm Kinect depth needs; and the separable solver runs in O(N),
// about 20-30 ms per 640x480 output on one core.
//
// Baselines selectable by `method`: bicubic (cv::resize), joint bilateral upsampling (Kopf et al.,
// "Joint bilateral upsampling", SIGGRAPH 2007) and the guided filter (He et al., TPAMI 2013,
// cv::ximgproc::guidedFilter) applied after bicubic upsampling.
//
// Contract for every method: pixel-centre convention (high-resolution pixel u sits at low-resolution
// coordinate (u + 0.5) / f - 0.5, as cv::resize and CameraIntrinsics::scaled); a high-resolution
// pixel is a hole when its nearest low-resolution pixel is (holes stay holes, nothing is filled);
// every output depth lies within [min, max] of the valid low-resolution depths in the 3x3 window
// around its nearest low-resolution pixel (nothing invented outside the range of valid neighbours).
#include <string>

#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

enum class SuperResolutionMethod {
  kEdgeAwareWls,    ///< The method above ("edge").
  kBicubic,         ///< cv::resize INTER_CUBIC ("bicubic").
  kJointBilateral,  ///< Joint bilateral upsampling ("jbu").
  kGuidedFilter,    ///< Bicubic, then the colour-guided filter ("guided").
};

/// "edge", "bicubic", "jbu", "guided" <-> the enum. Throws InputError naming the bad name.
SuperResolutionMethod superResolutionMethodFromString(const std::string& name);
std::string toString(SuperResolutionMethod method);

struct DepthSuperResolutionParams {
  /// Upsampling factor per side: 2 (thesis chapter 5) or 4; 1 copies the input.
  int factor = 2;
  SuperResolutionMethod method = SuperResolutionMethod::kEdgeAwareWls;

  // ---- kEdgeAwareWls ----
  double lambda = 300.0;     ///< Smoothness weight of the WLS (in units of the data weight).
  double color_sigma = 4.0;  ///< Static guidance: L2 RGB distance (0-255 levels) for weight 1/e.
  /// Dynamic guidance sigma in depth units; 0 = depth_sigma_per_noise x the noise sigma estimated
  /// from the low-resolution depth (robust MAD of neighbour differences), so metres and grey levels
  /// need no separate setting.
  double depth_sigma = 0.0;
  double depth_sigma_per_noise = 0.6;
  int reweighting_iterations = 3;         ///< Majorise-minimise steps after the colour-only solve.
  int solver_passes = 3;                  ///< T of the fast global smoother (row+column passes).
  double slope_lambda = 1000.0;           ///< Smoothing of the slope field g; 0 = no slope term.
  int edge_band_radius = 2;               ///< Edge band: E upsampled nearest, dilated by this (high-res px) ...
  int edge_median_radius = 3;             ///< ... and filtered by the weighted median of this radius.
  double edge_median_color_sigma = 10.0;  ///< Colour sigma (0-255 levels) of that median's weights.

  // ---- kJointBilateral ----
  int jbu_radius = 2;              ///< Window radius in low-resolution pixels.
  double jbu_spatial_sigma = 1.0;  ///< Low-resolution pixels.
  double jbu_color_sigma = 10.0;   ///< RGB L2 distance (0-255 levels).

  // ---- kGuidedFilter ----
  int guided_radius = 4;      ///< High-resolution pixels.
  double guided_eps = 100.0;  ///< Regularisation, in guide (colour, 0-255 levels) units squared.
};

/// Super-resolves a depth image guided by the high-resolution colour image; see the file comment.
class DepthSuperResolution {
 public:
  DepthSuperResolution() = default;
  explicit DepthSuperResolution(const DepthSuperResolutionParams& params) : params_(params) {}
  void setParams(const DepthSuperResolutionParams& params) { params_ = params; }
  const DepthSuperResolutionParams& params() const { return params_; }

  /// rgb_hr: CV_8UC3 (RGB) of factor x the depth's size; depth_lr: CV_32FC1, NaN (or <= 0) = hole, in
  /// any unit; depth_edges_lr: CV_8UC1 clean depth edges E of depth_lr (DepthEdgeExtractor), or empty
  /// (no edge band: the weighted median is skipped). depth_hr: CV_32FC1, NaN = hole.
  /// Throws InputError on bad input (types, sizes, factor).
  void compute(const cv::Mat& rgb_hr, const cv::Mat& depth_lr, const cv::Mat& depth_edges_lr, cv::Mat& depth_hr) const;

  /// Whole frame: colour bicubic, depth as above, mask nearest, intrinsics scaled (pixel-centre
  /// convention), "superres_x<f>_<method>" appended to steps. factor 1 copies the frame.
  /// A frame without colour is upsampled with kBicubic depth (nothing to guide the others).
  void compute(const RGBDFrame& frame_lr, const cv::Mat& depth_edges_lr, RGBDFrame& frame_hr) const;

 private:
  DepthSuperResolutionParams params_;
};

}  // namespace kinect3d
