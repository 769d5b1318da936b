#include "kinect3d_denoise/depth_edge_extractor.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

inline bool isHole(float z) { return !(z > 0.f) || !std::isfinite(z); }

/// Window of side h centred at (u, v), clipped to the image.
cv::Rect window(int u, int v, int h, const cv::Size& size) {
  const int r = h / 2;
  return cv::Rect(u - r, v - r, h, h) & cv::Rect(0, 0, size.width, size.height);
}

}  // namespace

struct DepthEdgeExtractor::Buffers {
  DepthEdgeResult result;  ///< of compute(rgb, depth, edges)
  cv::Mat holes, hole_weight, non_hole, non_hole_integral, flagged, labels;
  std::vector<cv::Point> false_edges, flagged_points;
  std::vector<cv::Point3f> samples;
  std::vector<uint8_t> region_flagged;
  NoisyDepthEdgeDetector noisy_depth;
  ColorEdgeDetector color;
};

void DepthEdgeExtractor::compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& edges) const {
  DepthEdgeResult& result = buffers_.get().result;
  compute(rgb, depth_m, result);
  result.edges.copyTo(edges);  // the caller's own image: the buffers are rewritten by the next call
}

void DepthEdgeExtractor::compute(const cv::Mat& rgb, const cv::Mat& depth_m, DepthEdgeResult& result) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("depth edges: depth must be CV_32FC1 metres");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size()))
    throw InputError("depth edges: colour image must be CV_8UC3 of the depth image's size");
  const DepthEdgeParams& p = params_;
  if (p.hole_window < 1 || p.hole_window % 2 == 0 || p.plane_window < 3 || p.plane_window % 2 == 0)
    throw InputError("depth edges: hole_window and plane_window must be odd");

  Buffers& b = buffers_.get();
  cv::Mat& holes = b.holes;
  holes.create(depth_m.size(), CV_8UC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* z = depth_m.ptr<float>(v);
    uint8_t* h = holes.ptr<uint8_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) h[u] = isHole(z[u]) ? 255 : 0;
  }

  b.noisy_depth.setParams(p.noisy_depth);
  b.noisy_depth.compute(depth_m, result.noisy_depth_edges);
  if (!rgb.empty()) {
    b.color.setParams(p.color);
    b.color.compute(rgb, holes, result.color_edges);
  } else {
    result.color_edges.create(depth_m.size(), CV_8UC1);
    result.color_edges.setTo(0);
  }

  // Eq. 4.1: E1(p) = E_in(p) and sum_q G_q * I_q < th, G an m x m Gaussian (sigma_m) summing to 1.
  // Outside the image counts as non-hole (MATLAB's zero padding).
  cv::Mat& hole_weight = b.hole_weight;
  holes.convertTo(hole_weight, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(hole_weight, hole_weight, cv::Size(p.hole_window, p.hole_window), p.hole_sigma, p.hole_sigma,
                   cv::BORDER_CONSTANT);
  const cv::Mat& e_in = result.noisy_depth_edges;
  result.boundary_edges.create(depth_m.size(), CV_8UC1);
  result.boundary_edges.setTo(0);
  std::vector<cv::Point>& false_edges = b.false_edges;
  false_edges.clear();
  for (int v = 0; v < depth_m.rows; ++v) {
    const uint8_t* e = e_in.ptr<uint8_t>(v);
    const float* w = hole_weight.ptr<float>(v);
    uint8_t* e1 = result.boundary_edges.ptr<uint8_t>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      if (!e[u]) continue;
      if (w[u] < p.hole_weight_threshold)
        e1[u] = 255;
      else
        false_edges.emplace_back(u, v);
    }
  }

  // Eqs. 4.2-4.5 on each remaining (false) edge pixel: fit z = a x + b y + c to the non-hole pixels
  // of the smallest h x h window (h = 21, 23, ...) that is >= 80% non-hole, and flag the pixel when
  // the variance of the perpendicular distances exceeds t. The fit comes from integral images of
  // the moments (O(1) per window); the variance of |distance| needs one pass over the window.
  // The window grows until it is 80% non-hole (integral image of the non-hole mask, O(1) per size);
  // then one pass over it accumulates the normal equations and a second the distances.
  cv::Mat& non_hole_integral = b.non_hole_integral;
  cv::compare(holes, 0, b.non_hole, cv::CMP_EQ);
  cv::integral(b.non_hole, non_hole_integral, CV_32S);
  auto box = [&](const cv::Rect& r) {
    const cv::Mat& s = non_hole_integral;
    return s.at<int>(r.y + r.height, r.x + r.width) - s.at<int>(r.y, r.x + r.width) - s.at<int>(r.y + r.height, r.x) +
           s.at<int>(r.y, r.x);
  };
  cv::Mat& flagged = b.flagged;
  flagged.create(depth_m.size(), CV_8UC1);
  flagged.setTo(0);
  std::vector<cv::Point>& flagged_points = b.flagged_points;
  flagged_points.clear();
  for (const cv::Point& e : false_edges) {
    cv::Rect win;
    double n = 0;
    for (int h = p.plane_window; h <= std::max(p.plane_window, p.plane_max_window); h += 2) {
      win = window(e.x, e.y, h, depth_m.size());
      n = box(win) / 255.0;
      if (n >= p.plane_min_valid_fraction * win.area()) break;
    }
    if (n < 3) continue;
    // Eq. 4.3 by its normal equations, in coordinates centred on the edge pixel. The window is
    // sampled on a grid of about plane_samples x plane_samples pixels: the fit and the variance of
    // Eq. 4.5 are statistics of the window, which the sample estimates, and the cost per false edge
    // stays the same however far h grows (large holes grow it to 61).
    const int samples_per_side = std::max(3, p.plane_samples);
    const int stride = std::max(1, (win.width + samples_per_side - 1) / samples_per_side);
    double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
    n = 0;
    std::vector<cv::Point3f>& samples = b.samples;  // the non-hole pixels, for the second pass
    samples.clear();
    for (int v = win.y; v < win.y + win.height; v += stride) {
      const float* z = depth_m.ptr<float>(v);
      const uint8_t* hole = holes.ptr<uint8_t>(v);
      const double y = v - e.y;
      for (int u = win.x; u < win.x + win.width; u += stride) {
        if (hole[u]) continue;
        const double x = u - e.x, zz = z[u];
        samples.emplace_back(static_cast<float>(u - e.x), static_cast<float>(v - e.y), z[u]);
        n += 1;
        sx += x;
        sy += y;
        sz += zz;
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * zz;
        syz += y * zz;
      }
    }
    cv::Matx33d a(sxx, sxy, sx, sxy, syy, sy, sx, sy, n);
    cv::Vec3d rhs(sxz, syz, sz), coeffs;
    if (!cv::solve(a, rhs, coeffs, cv::DECOMP_CHOLESKY) && !cv::solve(a, rhs, coeffs, cv::DECOMP_SVD)) continue;
    // Distances in quantisation steps (see DepthUnits): z is divided by the step at the window's depth.
    double step = 1.0;
    if (p.depth_units == DepthUnits::kKinectMetres) {
      const double z_mean = sz / n;
      step = std::max(1e-6, p.quantisation_step_per_m2 * z_mean * z_mean);
    }
    const double ca = coeffs[0] / step, cb = coeffs[1] / step, cc = coeffs[2] / step, inv_step = 1.0 / step;
    const double norm = std::sqrt(ca * ca + cb * cb + 1.0);  // Eq. 4.4
    if (n < 3) continue;
    double sum = 0, sum_sq = 0;
    for (const cv::Point3f& q : samples) {  // offsets are small integers: exact in float
      const double residual = std::abs(q.z * inv_step - ca * q.x - cb * double(q.y) - cc);
      sum += residual;
      sum_sq += residual * residual;
    }
    // Eq. 4.4's division by the plane's norm, once for the sums (var(g / k) = var(g) / k^2).
    const double variance = (sum_sq / n - (sum / n) * (sum / n)) / (norm * norm);
    if (variance > p.plane_variance_threshold) {  // Eq. 4.5
      flagged.at<uint8_t>(e) = 255;
      flagged_points.push_back(e);
    }
  }

  // J: the hole regions (8-connected) that a flagged false edge borders, plus the flagged pixels:
  // "a binary mask for the depth hole regions which contain ... true object boundaries".
  cv::Mat& labels = b.labels;
  const int count = cv::connectedComponents(holes, labels, 8, CV_32S);
  std::vector<uint8_t>& region_flagged = b.region_flagged;
  region_flagged.assign(count, 0);
  for (const cv::Point& e : flagged_points) {
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int u = e.x + du, v = e.y + dv;
        if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) continue;
        const int l = labels.at<int>(v, u);
        if (l > 0) region_flagged[l] = 1;
      }
  }
  flagged.copyTo(result.boundary_holes);
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    uint8_t* j = result.boundary_holes.ptr<uint8_t>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (region_flagged[l[u]]) j[u] = 255;
  }
  // J' = J dilated by a 3x3 square (colour edges may lie just outside the hole), E2 = J' . C (Eq. 4.6).
  cv::dilate(result.boundary_holes, result.boundary_holes_dilated,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(p.region_dilation, p.region_dilation)));
  cv::bitwise_and(result.boundary_holes_dilated, result.color_edges, result.hole_color_edges);
  // Eq. 4.7: E = E1 + E2 (binary union).
  cv::bitwise_or(result.boundary_edges, result.hole_color_edges, result.edges);
}

}  // namespace kinect3d
