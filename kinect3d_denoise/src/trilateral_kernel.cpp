#include "kinect3d_denoise/trilateral_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace kinect3d {

// Eq. 4.9, which path: "the shortest path connecting q and p" is not unique on a pixel grid. We use
// the digital straight segment from p to q: its pixel at Chebyshev distance k from p is
// round(k/m * (q - p)), m = |q - p|_inf. It is a shortest 8-connected path (one pixel per ring) and
// the closest one to the Euclidean segment, so it does not wind around the end of an edge or
// through a gap the way a geodesic (BFS) path inside the window would, which would let depth leak
// across broken Canny edges. Crucially these paths form a tree rooted at p (each pixel's path is
// its parent's path plus itself), so visibility of the whole n x n window is one O(n^2) sweep in
// ring order, blocked(q) = blocked(parent) | edge(parent), instead of walking every path, O(n^3).
// A diagonal step also counts as crossing when both pixels beside it are edge pixels, because an
// 8-connected edge has diagonal links the path would otherwise slip through.
TrilateralKernel::TrilateralKernel(const TrilateralKernelParams& params, int max_radius)
    : params_(params), max_radius_(std::max(1, max_radius)) {
  const double eps = params_.color_epsilon * 255.0;
  color_threshold_sq_ = static_cast<int>(std::ceil(eps * eps));  // compared with '<' below
  const int reach = max_radius_ + 1;
  const int side = 2 * reach + 1;
  std::vector<int> index_of(side * side, -1);
  offsets_.clear();
  for (int ring = 1; ring <= reach; ++ring) {
    for (int dv = -ring; dv <= ring; ++dv) {
      for (int du = -ring; du <= ring; ++du) {
        if (std::max(std::abs(du), std::abs(dv)) != ring) continue;
        Offset o{du, dv, ring, -1, false, 0, 0};
        if (ring > 1) {
          const double f = double(ring - 1) / ring;
          const int pu = static_cast<int>(std::lround(du * f)), pv = static_cast<int>(std::lround(dv * f));
          o.parent = index_of[(pv + reach) * side + (pu + reach)];
          o.diagonal = (pu != du) && (pv != dv);
          o.pdu = pu;
          o.pdv = pv;
        } else {
          o.diagonal = du != 0 && dv != 0;
        }
        index_of[(dv + reach) * side + (du + reach)] = static_cast<int>(offsets_.size());
        offsets_.push_back(o);
      }
    }
  }
  const int ws = 2 * max_radius_ + 1;
  spatial_.resize(ws * ws);
  const double inv = 1.0 / (2.0 * params_.spatial_sigma * params_.spatial_sigma);
  for (int dv = -max_radius_; dv <= max_radius_; ++dv)
    for (int du = -max_radius_; du <= max_radius_; ++du)
      spatial_[(dv + max_radius_) * ws + du + max_radius_] = std::exp(-(du * du + dv * dv) * inv);  // f_s
}

void TrilateralKernel::setImages(const cv::Mat& rgb, const cv::Mat& edges) {
  CV_Assert(rgb.empty() || rgb.type() == CV_8UC3);
  CV_Assert(edges.empty() || edges.type() == CV_8UC1);
  rgb_ = rgb;
  edges_ = edges;
  if (!edges_.empty()) {
    cv::compare(edges_, 0, edge_mask_, cv::CMP_NE);
    cv::integral(edge_mask_, edge_integral_, CV_32S);
  }
  linear_depth_step_ = 0;  // the edge and colour steps may have changed: recompute on next sweep
}

cv::Point TrilateralKernel::surrogate(int u, int v) const {
  if (!isEdge(u, v)) return {u, v};
  cv::Point best(u, v);
  int best_d = std::numeric_limits<int>::max();
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int x = u + du, y = v + dv;
      if ((du == 0 && dv == 0) || x < 0 || y < 0 || x >= edges_.cols || y >= edges_.rows || isEdge(x, y)) continue;
      int d = 0;
      if (!rgb_.empty()) {
        const cv::Vec3b& a = rgb_.ptr<cv::Vec3b>(v)[u];
        const cv::Vec3b& b = rgb_.ptr<cv::Vec3b>(y)[x];
        for (int k = 0; k < 3; ++k) d += (int(a[k]) - b[k]) * (int(a[k]) - b[k]);
      }
      if (d < best_d) {  // Eq. 4.11: argmin over non-edge 8-neighbours of |C(p) - C(u)|
        best_d = d;
        best = {x, y};
      }
    }
  }
  return best;
}

bool TrilateralKernel::weightedMean(const cv::Mat& depth, int u, int v, int radius, TrilateralTerms terms,
                                    float* mean) const {
  radius = std::min(radius, max_radius_);
  const bool fallback = terms == TrilateralTerms::kAllElseNoColor && !rgb_.empty();
  const bool edges = (terms == TrilateralTerms::kAll || terms == TrilateralTerms::kNoColor ||
                      terms == TrilateralTerms::kAllElseNoColor) &&
                     !edges_.empty();
  const bool color = (terms == TrilateralTerms::kAll || terms == TrilateralTerms::kColorOnly ||
                      terms == TrilateralTerms::kAllElseNoColor) &&
                     !rgb_.empty();
  const int reach = radius + 1;  // + 1: a surrogate origin is one pixel off p
  const bool inside = u - reach >= 0 && v - reach >= 0 && u + reach < depth.cols && v + reach < depth.rows;
  bool any_edge = false;
  if (edges) {
    // Edge pixels within the paths' reach (rows/cols clipped); none -> f_r = 1 everywhere.
    const int x0 = std::max(0, u - reach), y0 = std::max(0, v - reach);
    const int x1 = std::min(depth.cols, u + reach + 1), y1 = std::min(depth.rows, v + reach + 1);
    any_edge = edge_integral_.at<int>(y1, x1) - edge_integral_.at<int>(y0, x1) - edge_integral_.at<int>(y1, x0) +
                   edge_integral_.at<int>(y0, x0) >
               0;
  }
  if (fallback) {
    if (any_edge)
      return inside ? sweep<true, true, false, true>(depth, u, v, radius, mean)
                    : sweep<true, true, true, true>(depth, u, v, radius, mean);
    return inside ? sweep<false, true, false, true>(depth, u, v, radius, mean)
                  : sweep<false, true, true, true>(depth, u, v, radius, mean);
  }
  if (any_edge) {
    if (color)
      return inside ? sweep<true, true, false, false>(depth, u, v, radius, mean)
                    : sweep<true, true, true, false>(depth, u, v, radius, mean);
    return inside ? sweep<true, false, false, false>(depth, u, v, radius, mean)
                  : sweep<true, false, true, false>(depth, u, v, radius, mean);
  }
  if (color)
    return inside ? sweep<false, true, false, false>(depth, u, v, radius, mean)
                  : sweep<false, true, true, false>(depth, u, v, radius, mean);
  return inside ? sweep<false, false, false, false>(depth, u, v, radius, mean)
                : sweep<false, false, true, false>(depth, u, v, radius, mean);
}

void TrilateralKernel::weightedMeanRow3x3(const cv::Mat& depth, int v, float* out) const {
  const int cols = depth.cols;
  const float* z = depth.ptr<float>(v);
  // Truncation below one ring would cut ring 1 (p alone): leave that to the sweep.
  const bool interior_row = v >= 2 && v + 2 < depth.rows && params_.truncation >= 1.0;
  const bool color = !rgb_.empty(), edges = !edges_.empty();
  if (!interior_row || cols < 5) {
    for (int u = 0; u < cols; ++u)
      if (!std::isnan(z[u])) weightedMean(depth, u, v, 1, TrilateralTerms::kAll, &out[u]);
    return;
  }
  const int ws = 2 * max_radius_ + 1;
  const double* spatial_centre = spatial_.data() + max_radius_ * ws + max_radius_;
  const std::ptrdiff_t depth_step = depth.step1();
  const std::ptrdiff_t edge_step = edges ? edges_.step1() : 0;
  const uint8_t* e = edges ? edges_.ptr<uint8_t>(v) : nullptr;
  const uint8_t* c = color ? rgb_.ptr<uint8_t>(v) : nullptr;
  const std::ptrdiff_t rgb_step = color ? rgb_.step1() : 0;
  // Columns 2 .. cols - 3 of the row, one neighbour offset at a time over the whole row (so the
  // loops vectorise), in the sweep's order (ring 1: dv, then du), p first with weight 1: every
  // pixel's sums are the same additions in the same order as weightedMean()'s (adding 0 where q
  // does not take part changes nothing), so the result is bit for bit the same. A ring-1 q is
  // blocked only by the diagonal rule (both pixels beside a diagonal step are edges), edge pixels
  // support no one, and a truncation of >= 1 never cuts ring 1.
  const int u0 = 2, n = cols - 4;
  row_weight_.resize(n);
  row_value_.resize(n);
  double* weight = row_weight_.data();
  double* value = row_value_.data();
  const float* zp = z + u0;
  for (int k = 0; k < n; ++k) {
    weight[k] = 1.0;
    value[k] = zp[k];
  }
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      if (du == 0 && dv == 0) continue;
      const double w = spatial_centre[dv * ws + du];  // f_s
      const float* zq = z + dv * depth_step + u0 + du;
      const uint8_t* eq = edges ? e + dv * edge_step + u0 + du : nullptr;
      const uint8_t* side_x = edges ? e + u0 + du : nullptr;              // (u + du, v)
      const uint8_t* side_y = edges ? e + dv * edge_step + u0 : nullptr;  // (u, v + dv)
      const bool diagonal = du != 0 && dv != 0;
      const uint8_t* cp = color ? c + 3 * u0 : nullptr;
      const uint8_t* cq = color ? c + dv * rgb_step + 3 * (u0 + du) : nullptr;
      for (int k = 0; k < n; ++k) {
        bool take = !std::isnan(zq[k]);
        if (edges) take = take && !eq[k] && !(diagonal && side_x[k] && side_y[k]);
        if (color) {
          const int d0 = int(cq[3 * k]) - cp[3 * k], d1 = int(cq[3 * k + 1]) - cp[3 * k + 1],
                    d2 = int(cq[3 * k + 2]) - cp[3 * k + 2];
          take = take && d0 * d0 + d1 * d1 + d2 * d2 < color_threshold_sq_;  // f_i
        }
        weight[k] += take ? w : 0.0;
        value[k] += take ? w * zq[k] : 0.0;
      }
    }
  }
  for (int k = 0; k < n; ++k) {
    const int u = u0 + k;
    if (std::isnan(z[u])) continue;
    if (edges && e[u]) {
      weightedMean(depth, u, v, 1, TrilateralTerms::kAll, &out[u]);  // p on an edge: surrogate origin
      continue;
    }
    out[u] = static_cast<float>(value[k] / weight[k]);
  }
  for (int u : {0, 1, cols - 2, cols - 1})  // near the image border: the sweep with bounds
    if (!std::isnan(z[u])) weightedMean(depth, u, v, 1, TrilateralTerms::kAll, &out[u]);
}

template <bool kEdges, bool kColor, bool kBounds, bool kFallback>
bool TrilateralKernel::sweep(const cv::Mat& depth, int u, int v, int radius, float* mean) const {
  const int cols = depth.cols, rows = depth.rows;
  const size_t depth_step = depth.step1();
  if (linear_depth_step_ != depth_step || linear_.size() != offsets_.size()) {
    // Element offsets of every window offset in the three images, for this depth step.
    const std::ptrdiff_t es = edges_.empty() ? 0 : std::ptrdiff_t(edges_.step1());
    const std::ptrdiff_t cs = rgb_.empty() ? 0 : std::ptrdiff_t(rgb_.step1());
    linear_.resize(offsets_.size());
    for (size_t i = 0; i < offsets_.size(); ++i) {
      const Offset& o = offsets_[i];
      linear_[i] = {o.dv * std::ptrdiff_t(depth_step) + o.du, o.dv * es + o.du, o.dv * cs + 3 * o.du, o.pdv * es + o.du,
                    o.dv * es + o.pdu};
    }
    linear_depth_step_ = depth_step;
  }
  const float* depth_data = depth.ptr<float>();
  const uint8_t* edge_data = kEdges ? edges_.ptr<uint8_t>() : nullptr;
  const size_t edge_step = kEdges ? edges_.step1() : 0;
  const uint8_t* rgb_data = kColor ? rgb_.ptr<uint8_t>() : nullptr;
  const size_t rgb_step = kColor ? rgb_.step1() : 0;
  const uint8_t* color_p = kColor ? rgb_data + v * rgb_step + 3 * u : nullptr;
  cv::Point origin(u, v);
  if (kEdges && edge_data[v * edge_step + u]) origin = surrogate(u, v);  // Eq. 4.11
  // With a surrogate the paths start one pixel off, so one more ring covers p's whole window.
  const int shift = (origin.x != u || origin.y != v) ? 1 : 0;
  const int reach = radius + shift;
  const int ws = 2 * max_radius_ + 1;
  const double* spatial_centre = spatial_.data() + max_radius_ * ws + max_radius_;
  if (kEdges && blocked_.size() < offsets_.size()) blocked_.resize(offsets_.size());
  // blocks[i]: the path to offset i's children is blocked (i's path was, or i is an edge pixel).
  uint8_t* blocks = kEdges ? blocked_.data() : nullptr;
  const float* depth_origin = depth_data + origin.y * depth_step + origin.x;
  const uint8_t* edge_origin = kEdges ? edge_data + origin.y * edge_step + origin.x : nullptr;
  const uint8_t* rgb_origin = kColor ? rgb_data + origin.y * rgb_step + 3 * origin.x : nullptr;

  double weight = 0.0, value = 0.0;
  // p itself, when known (denoising): distance 0, same side, same colour.
  const float zp = depth_data[v * depth_step + u];
  if (!std::isnan(zp)) {
    weight = 1.0;
    value = zp;
  }
  double cutoff_sq = std::isnan(zp) ? std::numeric_limits<double>::infinity() : params_.truncation;
  // kFallback: the f_s f_r mean (no f_i) is accumulated alongside, with its own truncation, for as
  // long as no pixel has passed f_i (only then is it the answer).
  double nc_weight = weight, nc_value = value, nc_cutoff_sq = cutoff_sq;
  bool nc_open = kFallback && weight <= 0.0;
  int last_ring = 0;
  const size_t count = offsets_.size();
  for (size_t i = 0; i < count; ++i) {
    const Offset& o = offsets_[i];
    if (o.ring != last_ring) {
      if (o.ring > reach) break;
      last_ring = o.ring;
      const double min_dist = o.ring - shift;  // lower bound of |q - p| in this ring
      if (kFallback && nc_open && min_dist > 0 && min_dist * min_dist > nc_cutoff_sq) nc_open = false;
      if (min_dist > 0 && min_dist * min_dist > cutoff_sq) break;  // (infinite while nothing passed f_i)
    }
    const int x = origin.x + o.du, y = origin.y + o.dv;
    if (kBounds && (x < 0 || y < 0 || x >= cols || y >= rows)) {
      if (kEdges) blocks[i] = 1;
      continue;
    }
    const LinearOffset& lo = linear_[i];
    bool b = false;
    if (kEdges) {
      // The parent (the origin for ring 1, never counted) blocks when its path was blocked or it
      // is an edge pixel; a diagonal step also when both pixels beside it are edges.
      if (o.parent >= 0) b = blocks[o.parent];
      if (!b && o.diagonal) b = edge_origin[lo.edge_side_x] && edge_origin[lo.edge_side_y];
      const bool edge_q = edge_origin[lo.edge] != 0;
      blocks[i] = b || edge_q;
      // q on an edge: Eq. 4.9 excludes q from the path, which lets an edge pixel's depth (the
      // foreground's, where a colour edge lies on the object's rim) reach the hole pixel just
      // across it; that pixel is then on the "same side" as the whole hole and carries the wrong
      // depth into it. Edge pixels are ambiguous (that is why p gets a surrogate), so they support
      // no one.
      if (b || edge_q) continue;  // f_r
    }
    const int du = x - u, dv = y - v;
    if (shift && (du > radius || du < -radius || dv > radius || dv < -radius || (du == 0 && dv == 0))) continue;
    const float z = depth_origin[lo.depth];
    if (std::isnan(z)) continue;
    if (kFallback && nc_open) {
      const double w = spatial_centre[dv * ws + du];
      nc_weight += w;
      nc_value += w * z;
      const double cut = double(du) * du + double(dv) * dv + params_.truncation;
      if (cut < nc_cutoff_sq) nc_cutoff_sq = cut;
    }
    if (kColor) {
      const uint8_t* c = rgb_origin + lo.rgb;
      const int d0 = int(c[0]) - color_p[0], d1 = int(c[1]) - color_p[1], d2 = int(c[2]) - color_p[2];
      if (d0 * d0 + d1 * d1 + d2 * d2 >= color_threshold_sq_) continue;  // f_i = 0
    }
    if (kFallback) nc_open = false;                 // a pixel passes f_i: the kAll mean is the answer
    const double w = spatial_centre[dv * ws + du];  // f_s
    weight += w;
    value += w * z;
    const double cut = double(du) * du + double(dv) * dv + params_.truncation;
    if (cut < cutoff_sq) cutoff_sq = cut;
  }
  if (kFallback && weight <= 0.0) {
    weight = nc_weight;
    value = nc_value;
  }
  if (weight <= 0.0) return false;
  *mean = static_cast<float>(value / weight);
  return true;
}

}  // namespace kinect3d
