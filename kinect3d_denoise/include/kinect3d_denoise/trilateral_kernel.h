#pragma once
// The edge- and colour-aware trilateral weights of Eq. 4.8, shared by the hole filler (Algorithm
// 4.1) and the homogeneous-region denoiser:
//   D(p) = 1/k_p sum_{q in N_n(p), q known} D(q) f_s(|q - p|) f_r(E, q, p) f_i(C, q, p)
// with f_s a Gaussian (sigma_d), f_r the binary "no edge between q and p" kernel (Eq. 4.9),
// f_i the binary colour kernel |C(q) - C(p)| < epsilon (Eq. 4.10), and the surrogate p' of
// Eq. 4.11 standing in for p when p lies on an edge.
#include <algorithm>
#include <vector>

#include <opencv2/core.hpp>

namespace kinect3d {

struct TrilateralKernelParams {
  double spatial_sigma = 1.0;  ///< sigma_d of f_s (pixels), Eq. 4.8.
  double color_epsilon = 0.1;  ///< epsilon of f_i, Euclidean RGB distance with channels in [0, 1] (Eq. 4.10).
  /// Rings of the window farther than sqrt(d0^2 + truncation) from p, d0 the nearest contributing
  /// pixel, are skipped: each of their pixels weighs less than exp(-truncation / 2) of the nearest
  /// one (13.8 -> 1e-3; together < 0.5% of k_p for sigma_d = 1), so the mean moves by < 0.5% of the
  /// depth spread of the same-side pixels of the window, while large windows cost what small ones
  /// do. A huge value gives the exact sum.
  double truncation = 13.8;
};

/// Which kernels a weighted mean uses; the hole filler falls back in this order when no pixel of
/// the window passes all of them.
enum class TrilateralTerms {
  kAll,          ///< f_s f_r f_i, Eq. 4.8
  kNoColor,      ///< f_s f_r: same side of the edges, any colour
  kColorOnly,    ///< f_s f_i: for a region closed by edges with no depth inside, the similar colour
  kSpatialOnly,  ///< f_s
  /// kAll, or where no pixel of the window passes f_i, kNoColor: the hole filler's first two
  /// choices from one sweep (the same result as kAll then kNoColor, at the cost of one).
  kAllElseNoColor,
};

class TrilateralKernel {
 public:
  /// max_radius: the largest half window (n = 2 r + 1) evaluate() will be called with.
  TrilateralKernel(const TrilateralKernelParams& params, int max_radius);
  const TrilateralKernelParams& params() const { return params_; }
  int maxRadius() const { return max_radius_; }
  /// Whether a kernel built with these arguments would be this one (so it can be kept and reused).
  bool builtFor(const TrilateralKernelParams& params, int max_radius) const {
    return params.spatial_sigma == params_.spatial_sigma && params.color_epsilon == params_.color_epsilon &&
           params.truncation == params_.truncation && std::max(1, max_radius) == max_radius_;
  }

  /// rgb: CV_8UC3 or empty (then f_i is 1); edges: CV_8UC1 non-zero = clean depth edge, or empty.
  /// Both are referenced, not copied, and must outlive the evaluate() calls.
  void setImages(const cv::Mat& rgb, const cv::Mat& edges);

  /// The weighted mean of Eq. 4.8 at pixel (u, v) over the (2 radius + 1)^2 window of `depth`
  /// (CV_32FC1; NaN = unknown, never used as q) with the given kernels. Returns false when no
  /// pixel of the window passes them (k_p = 0). p itself takes part when known (denoising).
  bool weightedMean(const cv::Mat& depth, int u, int v, int radius, TrilateralTerms terms, float* mean) const;

  /// weightedMean(depth, u, v, 1, kAll, &out[u]) for every known pixel u of row v (the 3 x 3
  /// denoising of valid pixels), other entries of out untouched: the same values, with the common
  /// case (p inside the image and not on an edge: one ring, no paths to follow) inlined.
  void weightedMeanRow3x3(const cv::Mat& depth, int v, float* out) const;

  /// Eq. 4.11: the non-edge 8-neighbour of (u, v) with the closest colour, or (u, v) itself when
  /// it is not an edge pixel or has no such neighbour.
  cv::Point surrogate(int u, int v) const;

  bool isEdge(int u, int v) const { return !edges_.empty() && edges_.ptr<uint8_t>(v)[u] != 0; }

 private:
  struct Offset {
    int du, dv;
    int ring;       ///< Chebyshev distance from the path's origin
    int parent;     ///< index of the previous pixel of the path towards the origin (-1 for ring 1)
    bool diagonal;  ///< step parent -> this is diagonal (both side pixels must be checked)
    int pdu, pdv;   ///< the parent's offset (0, 0 for ring 1: the origin)
  };
  /// Offsets in elements of the current images (depth, edges, colour), by offset index: set by
  /// sweep() for the depth image's step (the edge and colour steps are fixed by setImages()).
  struct LinearOffset {
    std::ptrdiff_t depth, edge, rgb;
    std::ptrdiff_t edge_side_x, edge_side_y;  ///< (du, pdv) and (pdu, dv): the pixels beside a diagonal step
  };
  TrilateralKernelParams params_;
  int max_radius_;
  int color_threshold_sq_;       ///< epsilon^2 in 8-bit units squared summed over channels
  std::vector<Offset> offsets_;  ///< ring order, up to max_radius + 1 (the surrogate shifts the origin)
  std::vector<double> spatial_;  ///< f_s by (du, dv) relative to p, (2 max_radius + 1)^2
  template <bool kEdges, bool kColor, bool kBounds, bool kFallback>
  bool sweep(const cv::Mat& depth, int u, int v, int radius, float* mean) const;

  cv::Mat rgb_, edges_;
  cv::Mat edge_mask_, edge_integral_;     ///< to skip the visibility sweep where a window holds no edge at all
  mutable std::vector<uint8_t> blocked_;  ///< scratch of weightedMean(): one kernel per thread
  mutable std::vector<LinearOffset> linear_;
  mutable std::vector<double> row_weight_, row_value_;  ///< scratch of weightedMeanRow3x3()
  mutable size_t linear_depth_step_ = 0;
};

}  // namespace kinect3d
