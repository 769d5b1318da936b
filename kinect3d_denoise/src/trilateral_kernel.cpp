#include "kinect3d_denoise/trilateral_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
        Offset o{du, dv, ring, -1, false};
        if (ring > 1) {
          const double f = double(ring - 1) / ring;
          const int pu = static_cast<int>(std::lround(du * f)), pv = static_cast<int>(std::lround(dv * f));
          o.parent = index_of[(pv + reach) * side + (pu + reach)];
          o.diagonal = (pu != du) && (pv != dv);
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

void TrilateralKernel::evaluate(const cv::Mat& depth, int u, int v, int radius, Sums* sums) const {
  *sums = Sums();
  radius = std::min(radius, max_radius_);
  const int cols = depth.cols, rows = depth.rows;
  const bool has_color = !rgb_.empty();
  const bool has_edges = !edges_.empty();
  const cv::Vec3b color_p = has_color ? rgb_.ptr<cv::Vec3b>(v)[u] : cv::Vec3b();
  const cv::Point origin = has_edges ? surrogate(u, v) : cv::Point(u, v);
  // With a surrogate the paths start one pixel off, so one more ring covers p's whole window.
  const int reach = radius + ((origin.x != u || origin.y != v) ? 1 : 0);
  const int ws = 2 * max_radius_ + 1;

  // blocked[i] for offsets_[i]; thread_local scratch avoids an allocation per pixel.
  thread_local std::vector<uint8_t> blocked;
  if (blocked.size() < offsets_.size()) blocked.resize(offsets_.size());

  double nearest_sq = -1.0;  // squared distance to p of the nearest pixel passing all three kernels
  const double truncation = params_.truncation;
  for (size_t i = 0; i < offsets_.size(); ++i) {
    const Offset& o = offsets_[i];
    if (o.ring > reach) break;
    if (nearest_sq >= 0.0) {
      const double min_dist = o.ring - (reach - radius);  // lower bound of |q - p| in this ring
      if (min_dist > 0 && min_dist * min_dist > nearest_sq + truncation) break;
    }
    const int x = origin.x + o.du, y = origin.y + o.dv;
    if (x < 0 || y < 0 || x >= cols || y >= rows) {
      blocked[i] = 1;
      continue;
    }
    bool b = false;
    if (has_edges) {
      int px = origin.x, py = origin.y;  // the parent pixel (the origin for ring 1, never counted)
      if (o.parent >= 0) {
        const Offset& po = offsets_[o.parent];
        px = origin.x + po.du;
        py = origin.y + po.dv;
        b = blocked[o.parent] || isEdge(px, py);
      }
      if (!b && o.diagonal) b = isEdge(x, py) && isEdge(px, y);
    }
    blocked[i] = b;
    const int du = x - u, dv = y - v;
    if (std::abs(du) > radius || std::abs(dv) > radius || (du == 0 && dv == 0)) continue;
    const float z = depth.ptr<float>(y)[x];
    if (std::isnan(z)) continue;
    ++sums->known;
    const double w = spatial_[(dv + max_radius_) * ws + du + max_radius_];  // f_s
    sums->weight[2] += w;
    sums->value[2] += w * z;
    if (b) continue;  // f_r = 0
    sums->weight[1] += w;
    sums->value[1] += w * z;
    if (has_color) {
      const cv::Vec3b& c = rgb_.ptr<cv::Vec3b>(y)[x];
      int d = 0;
      for (int k = 0; k < 3; ++k) d += (int(c[k]) - color_p[k]) * (int(c[k]) - color_p[k]);
      if (d >= color_threshold_sq_) continue;  // f_i = 0
    }
    sums->weight[0] += w;
    sums->value[0] += w * z;
    const double dist_sq = double(du) * du + double(dv) * dv;
    if (nearest_sq < 0.0 || dist_sq < nearest_sq) nearest_sq = dist_sq;
  }
  // p itself, when known (denoising): distance 0, same side, same colour.
  const float zp = depth.ptr<float>(v)[u];
  if (!std::isnan(zp)) {
    ++sums->known;
    for (int t = 0; t < 3; ++t) {
      sums->weight[t] += 1.0;
      sums->value[t] += zp;
    }
  }
}

}  // namespace kinect3d
