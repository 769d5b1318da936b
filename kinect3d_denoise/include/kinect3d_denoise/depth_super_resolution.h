#pragma once
// Colour-guided depth super-resolution (thesis chapter 5): depth x2 (or x4) that keeps object
// boundaries sharp and averages the sensor noise away, colour x2 bicubic, intrinsics scaled.
//
// Method (kEdgeAwareWls): a robust weighted-least-squares solve on the high-resolution grid,
//
//   E(u) = sum_p c_p (u_p - d_p)^2 + lambda * sum_{p~q} w_pq (u_p - u_q - g_pq)^2
//
// with d the bicubic upsampled depth, c_p its weight (below 1 only in the depth-edge band), p~q
// 4-neighbours, and
//   w_pq = exp(-|I_p - I_q| / color_sigma)            static guidance: the bicubic colour image
//        * exp(-(u_p - u_q)^2 / (2 depth_sigma^2))    dynamic guidance: the current depth estimate
//        * (0 on links into holes, so holes neither give nor take depth)
// minimised by iterative reweighting, i.e. the static/dynamic (SD) filter of
//   B. Ham, M. Cho, J. Ponce, "Robust guided image filtering using nonconvex potentials", TPAMI 2018,
// whose majorise-minimise steps are WLS problems, each solved with the separable fast global smoother of
//   D. Min, S. Choi, J. Lu, B. Ham, K. Sohn, M. N. Do, "Fast global image smoothing based on weighted
//   least squares", TIP 2014 (row and column tridiagonal solves, lambda decreasing over T passes).
// The last solve uses a slope field g (the bicubic data's slopes averaged along depth-only weights,
// with blurred-edge slopes rejected as outliers), so slanted surfaces are not flattened into terraces
// by the first-order prior near borders and texture edges.
// Depth edges: in a band around the clean depth edges E of the low-resolution image (thesis 4.2.3,
// DepthEdgeExtractor), where the low-resolution depths do jump, the bicubic data (an interpolation
// across the edge) weighs less in every solve, so the band is filled along the weights from the side
// its colour belongs to; then each band pixel takes the colour- and distance-weighted median of the
// solved depths around it outside the band (the weighted median of Min et al., "Depth video
// enhancement based on weighted mode filtering", TIP 2012, in its median form), so a pixel on a depth
// edge takes a depth from one side or the other and never an average of both: depth edges are not
// interpolated across.
//
// Why this fits: the dynamic term is what a colour-only WLS lacks (it blurs depth edges where
// foreground and background have similar colours, and follows texture edges in flat depth); the
// noise-adaptive depth_sigma (estimated from the input) makes it robust to the Kinect's noise
// without tuning per unit; a WLS averages far more samples than a local filter in smooth regions,
// which the 1.8 mm-step, sigma ~1-3 mm Kinect depth needs; and the separable solver runs in O(N),
// about 35-40 ms per 640x480 output on one core.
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
#include <variant>
#include <vector>

#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_denoise/depth_edge_extractor.h"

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
  double color_sigma = 5.0;  ///< Static guidance: L2 RGB distance (0-255 levels) for weight 1/e.
  /// Dynamic guidance sigma in depth units; 0 = depth_sigma_per_noise x the noise sigma estimated
  /// from the low-resolution depth (robust MAD of neighbour differences), so metres and grey levels
  /// need no separate setting.
  double depth_sigma = 0.0;
  double depth_sigma_per_noise = 0.3;
  int reweighting_iterations = 3;  ///< Majorise-minimise steps after the colour-only solve.
  int solver_passes = 3;           ///< T of the fast global smoother (row+column passes).
  double slope_lambda = 1000.0;    ///< Smoothing of the slope field g; 0 = no slope term.
  /// lambda of the last, slope-compensated solve: larger than `lambda`, since with the slope term a
  /// strong prior no longer flattens slanted surfaces.
  double slope_solve_lambda = 1000.0;
  /// Slope estimation rounds: slopes of the data smoothed, then a slope-compensated solve.
  int slope_rounds = 1;
  /// Data slopes that differ from the current estimate's by more than about this x depth_sigma are
  /// outliers (a blurred edge in the bicubic data) and do not count in the slope field.
  double slope_outlier_sigma_per_depth_sigma = 3.0;
  int slope_solver_passes = 1;  ///< T for smoothing the slope field (a smooth field: one pass is enough).
  /// Edge band: E upsampled nearest, dilated by this radius in low-resolution pixels (x factor,
  /// rounded: 1 high-resolution pixel at x2, 2 at x4) ...
  double edge_band_radius_lr = 0.5;
  /// ... kept only where the low-resolution 3x3 depth range exceeds this x the estimated noise sigma
  /// (a real discontinuity; the extractor's relative thresholds find noise edges on edge-free surfaces) ...
  double edge_min_jump_per_noise = 5.0;
  /// ... where the bicubic data, which interpolates across the edge, weighs this much in every solve ...
  double edge_data_weight = 0.3;
  /// ... and that is finally replaced by the weighted median of the pixels outside the band within this
  /// radius (low-resolution pixels, x factor: the window must reach past the band on both sides).
  double edge_median_radius_lr = 1.5;
  /// Band pixels whose window spans less than this x depth_sigma hold no depth edge and are left as solved.
  double edge_median_min_jump_per_depth_sigma = 10.0;
  double edge_median_color_sigma = 10.0;  ///< Colour sigma (0-255 levels) of that median's weights.

  // ---- kJointBilateral ----
  int jbu_radius = 2;              ///< Window radius in low-resolution pixels.
  double jbu_spatial_sigma = 1.0;  ///< Low-resolution pixels.
  double jbu_color_sigma = 10.0;   ///< RGB L2 distance (0-255 levels).

  // ---- kGuidedFilter ----
  int guided_radius = 4;      ///< High-resolution pixels.
  double guided_eps = 100.0;  ///< Regularisation, in guide (colour, 0-255 levels) units squared.
};

/// A tunable of DepthSuperResolutionParams by name: the `superres` node's parameters, the `kinect3d
/// superres` options and the benchmark's options are all generated from this one table.
struct SuperResolutionParamRef {
  std::string name;
  std::string doc;
  std::variant<double*, int*> value;
};
/// Every numeric parameter of `params` (the method is a string, see toString()).
std::vector<SuperResolutionParamRef> superResolutionParamTable(DepthSuperResolutionParams& params);

/// The clean depth edges E (DepthEdgeExtractor) of a low-resolution depth image whose colour image is
/// given at high resolution (the benchmark's and `kinect3d superres`' case): the colour is area-averaged
/// to the depth's size first. rgb_hr may also be of the depth's size.
cv::Mat superResolutionEdges(const cv::Mat& rgb_hr, const cv::Mat& depth_lr, const DepthEdgeParams& params);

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
