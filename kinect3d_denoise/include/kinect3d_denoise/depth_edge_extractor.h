#pragma once
// Clean depth edges (thesis section 4.2.3): the edges of a noisy depth image that are true object
// boundaries, with the boundaries inside hole regions recovered from the colour image.
//
//   E_in  noisy depth edges (4.2.2, NoisyDepthEdgeDetector)
//   C     colour edges with the adaptive in-hole threshold (4.2.1, ColorEdgeDetector)
//   E1    edges of E_in with few holes nearby                       (Eq. 4.1)
//   J     hole regions next to a false edge whose plane fit is poor (Eqs. 4.2-4.5)
//   J'    J dilated by a 3x3 square
//   E2  = J' . C                                                     (Eq. 4.6)
//   E   = E1 + E2                                                    (Eq. 4.7)
#include <opencv2/core.hpp>

#include "kinect3d_denoise/color_edge_detector.h"
#include "kinect3d_denoise/noisy_depth_edge_detector.h"
#include "kinect3d_denoise/scratch.h"

namespace kinect3d {

/// The unit in which the plane-fit variance threshold t of Eq. 4.5 is expressed.
enum class DepthUnits {
  /// Depth in metres from a Kinect v1: distances to the plane are divided by the sensor's depth
  /// quantisation step at that depth, quantisation_step_per_m2 * z^2 (DESIGN.md section 6), so t
  /// means the same thing at every range.
  kKinectMetres,
  /// Depth already in quantisation steps (the Middlebury benchmark's 8-bit grey levels, handed in
  /// as they are): distances are used as they are. The thesis' t = 0.09 sits just above the
  /// variance of 8-bit rounding on a slanted plane (1/12), i.e. it means "flat within quantisation".
  kQuantisationSteps,
};

struct DepthEdgeParams {
  ColorEdgeParams color;                  ///< 4.2.1, incl. the adaptive in-hole threshold.
  NoisyDepthEdgeParams noisy_depth;       ///< 4.2.2.
  int hole_window = 9;                    ///< m of Eq. 4.1 (odd).
  double hole_sigma = 1.0;                ///< sigma_m of Eq. 4.1 (pixels).
  double hole_weight_threshold = 0.055;   ///< th of Eq. 4.1: sum of Gaussian weights of holes.
  int plane_window = 21;                  ///< Initial h of Eq. 4.3 (odd); grown by 2 ...
  double plane_min_valid_fraction = 0.8;  ///< ... until this fraction of the h x h window is non-hole.
  int plane_max_window = 61;              ///< ... or h reaches this (bounds the work on huge holes).
  /// The plane fit and the variance of Eqs. 4.3-4.5 are statistics of the window, estimated on a grid
  /// of about plane_samples x plane_samples of its pixels (every 2nd pixel of h = 21): the same
  /// decision at a quarter of the cost (bench denoise: MAE and boundary MAE gains unchanged to 0.1 %).
  int plane_samples = 11;
  double plane_variance_threshold = 0.09;  ///< t of Eq. 4.5, in units of depth_units squared.
  DepthUnits depth_units = DepthUnits::kKinectMetres;
  double quantisation_step_per_m2 = 2.85e-3;  ///< Kinect v1 step = this * z^2 (m), for kKinectMetres.
  int region_dilation = 3;                    ///< Side of the square that dilates J into J' (Eq. 4.6).
};

/// Every intermediate image of 4.2.3, CV_8UC1 with 255 = set, for debugging and the benchmark
/// (J' is the object-boundary hole mask of Eq. 4.13).
struct DepthEdgeResult {
  cv::Mat noisy_depth_edges;       ///< E_in
  cv::Mat color_edges;             ///< C
  cv::Mat boundary_edges;          ///< E1
  cv::Mat boundary_holes;          ///< J
  cv::Mat boundary_holes_dilated;  ///< J'
  cv::Mat hole_color_edges;        ///< E2
  cv::Mat edges;                   ///< E
};

/// Extracts the clean depth edge image E of a registered colour/depth pair. Used by the hole
/// filler (4.2.4) and by depth super-resolution (chapter 5).
class DepthEdgeExtractor {
 public:
  DepthEdgeExtractor() = default;
  explicit DepthEdgeExtractor(const DepthEdgeParams& params) : params_(params) {}

  void setParams(const DepthEdgeParams& params) { params_ = params; }
  const DepthEdgeParams& params() const { return params_; }

  /// rgb: CV_8UC3 (RGB order) of the same size as depth_m: CV_32FC1, NaN (or <= 0) = hole.
  /// edges: CV_8UC1, 255 on the clean depth edges E. Throws InputError on bad input.
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& edges) const;
  /// Same, keeping every intermediate image (written into result's images where they already
  /// have the right size and type).
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, DepthEdgeResult& result) const;

 private:
  struct Buffers;
  DepthEdgeParams params_;
  Scratch<Buffers> buffers_;  ///< intermediate images and the two detectors, reused across calls
};

}  // namespace kinect3d
