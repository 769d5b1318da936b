#include "kinect3d_denoise/kinect_degradation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void KinectDegradation::compute(const cv::Mat& truth, cv::Mat& degraded) const {
  if (truth.empty() || truth.type() != CV_32FC1) throw InputError("degradation: ground truth must be CV_32FC1");
  const KinectDegradationParams& p = params_;
  const int cols = truth.cols, rows = truth.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto valid = [&](int u, int v) {
    const float z = truth.ptr<float>(v)[u];
    return std::isfinite(z) && z > 0.f;
  };
  auto nearer = [&](float a, float b) { return p.larger_is_nearer ? a > b : a < b; };

  cv::Mat drop = cv::Mat::zeros(truth.size(), CV_8UC1);
  cv::Mat discontinuity = cv::Mat::zeros(truth.size(), CV_8UC1);
  // Discontinuities between horizontal and vertical neighbours; shadows from horizontal ones.
  for (int v = 0; v < rows; ++v) {
    const float* z = truth.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      if (!valid(u, v)) continue;
      if (v + 1 < rows && valid(u, v + 1) && std::abs(truth.ptr<float>(v + 1)[u] - z[u]) > p.discontinuity_threshold) {
        discontinuity.ptr<uint8_t>(v)[u] = 255;
        discontinuity.ptr<uint8_t>(v + 1)[u] = 255;
      }
      if (u + 1 >= cols || !valid(u + 1, v)) continue;
      const float jump = std::abs(z[u + 1] - z[u]);
      if (jump <= p.discontinuity_threshold) continue;
      discontinuity.ptr<uint8_t>(v)[u] = discontinuity.ptr<uint8_t>(v)[u + 1] = 255;
      // Projector on the right (+1): the background just left of a foreground edge is in shadow.
      const int far_u = p.projector_side > 0 ? u : u + 1;
      const int near_u = p.projector_side > 0 ? u + 1 : u;
      if (!nearer(z[near_u], z[far_u])) continue;
      int width = static_cast<int>(std::lround(jump * p.shadow_px_per_unit));
      if (p.shadow_jitter_px > 0)
        width += std::uniform_int_distribution<int>(-p.shadow_jitter_px, p.shadow_jitter_px)(rng);
      width = std::clamp(width, p.min_shadow_px, p.max_shadow_px);
      const int dir = p.projector_side > 0 ? -1 : +1;
      for (int k = 0; k < width; ++k) {
        const int x = far_u + dir * k;
        if (x < 0 || x >= cols) break;
        // The shadow covers background only: stop at anything nearer than the occluder's background.
        if (!valid(x, v) || nearer(z[x], z[far_u] + (p.larger_is_nearer ? 1 : -1) * p.discontinuity_threshold)) break;
        drop.ptr<uint8_t>(v)[x] = 255;
      }
    }
  }
  // Drop-outs at the discontinuities, on the far side only (the structural holes are the far
  // side's, 4.3.1 and issue 4; the near surface is measured up to its rim): from the far pixel of
  // every jump between 4-neighbours, edge_band_px + 1 pixels going away from the near one, up to
  // anything nearer than that far pixel's surface.
  if (p.edge_band_px >= 0 && p.edge_band_dropout > 0) {
    cv::Mat band = cv::Mat::zeros(truth.size(), CV_8UC1);
    const int steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int v = 0; v < rows; ++v) {
      for (int u = 0; u < cols; ++u) {
        if (!valid(u, v)) continue;
        const float z_near = truth.ptr<float>(v)[u];
        for (const auto& s : steps) {
          const int fu = u + s[0], fv = v + s[1];
          if (fu < 0 || fv < 0 || fu >= cols || fv >= rows || !valid(fu, fv)) continue;
          const float z_far = truth.ptr<float>(fv)[fu];
          if (std::abs(z_far - z_near) <= p.discontinuity_threshold || !nearer(z_near, z_far)) continue;
          const float limit = z_far + (p.larger_is_nearer ? 1 : -1) * static_cast<float>(p.discontinuity_threshold);
          for (int k = 0; k <= p.edge_band_px; ++k) {
            const int x = fu + s[0] * k, y = fv + s[1] * k;
            if (x < 0 || y < 0 || x >= cols || y >= rows || !valid(x, y) || nearer(truth.ptr<float>(y)[x], limit))
              break;
            band.ptr<uint8_t>(y)[x] = 255;
          }
        }
      }
    }
    for (int v = 0; v < rows; ++v)
      for (int u = 0; u < cols; ++u)
        if (band.ptr<uint8_t>(v)[u] && uniform(rng) < p.edge_band_dropout) drop.ptr<uint8_t>(v)[u] = 255;
  }
  // Flat areas: far from every discontinuity.
  cv::Mat distance;
  cv::distanceTransform(discontinuity == 0, distance, cv::DIST_L2, 3);
  cv::Mat flat = (distance > p.flat_margin_px);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u)
      if (flat.ptr<uint8_t>(v)[u] && uniform(rng) < p.random_hole_fraction) drop.ptr<uint8_t>(v)[u] = 255;
  const int blobs = static_cast<int>(std::lround(p.blobs_per_megapixel * cols * rows / 1e6));
  std::uniform_int_distribution<int> pick_u(0, cols - 1), pick_v(0, rows - 1);
  std::uniform_int_distribution<int> pick_r(p.min_blob_radius_px, std::max(p.min_blob_radius_px, p.max_blob_radius_px));
  cv::Mat blob_mask = cv::Mat::zeros(truth.size(), CV_8UC1);
  for (int b = 0; b < blobs; ++b) {
    int u = 0, v = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      u = pick_u(rng);
      v = pick_v(rng);
      if (flat.ptr<uint8_t>(v)[u]) break;
    }
    for (int disc = 0; disc < 3; ++disc) {
      const int r = pick_r(rng);
      const int cu = u + static_cast<int>(std::lround((uniform(rng) - 0.5) * r * 2));
      const int cv_ = v + static_cast<int>(std::lround((uniform(rng) - 0.5) * r * 2));
      cv::circle(blob_mask, cv::Point(cu, cv_), r, cv::Scalar(255), cv::FILLED);
    }
  }
  drop |= blob_mask & flat;

  degraded.create(truth.size(), CV_32FC1);
  for (int v = 0; v < rows; ++v) {
    const float* z = truth.ptr<float>(v);
    const uint8_t* d = drop.ptr<uint8_t>(v);
    float* out = degraded.ptr<float>(v);
    for (int u = 0; u < cols; ++u) {
      if (!valid(u, v) || d[u]) {
        out[u] = nan;
        continue;
      }
      double value = z[u] + p.noise_sigma * normal(rng);
      if (p.quantisation_step > 0) value = std::round(value / p.quantisation_step) * p.quantisation_step;
      if (value <= 0) value = p.quantisation_step > 0 ? p.quantisation_step : z[u];
      out[u] = static_cast<float>(value);
    }
  }
}

}  // namespace kinect3d
