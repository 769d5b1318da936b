#include "kinect3d_modeling/view_color_blender.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <opencv2/core/utility.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

struct Sample {
  Eigen::Vector3f rgb;
  float weight;
};

struct PreparedView {
  const RGBDFrame* frame = nullptr;
  Eigen::Matrix3f rotation_t;  ///< object -> view rotation (R^T)
  Eigen::Vector3f centre;      ///< camera centre in the object frame
};

/// Weighted median of one channel (samples sorted by value, first one reaching half the total weight).
float weightedMedian(std::vector<std::pair<float, float>>& values) {
  std::sort(values.begin(), values.end());
  float total = 0.f;
  for (const auto& v : values) total += v.second;
  float cumulative = 0.f;
  for (const auto& v : values) {
    cumulative += v.second;
    if (cumulative >= 0.5f * total) return v.first;
  }
  return values.back().first;
}

Eigen::Vector3f bilinearRgb(const cv::Mat& rgb, float u, float v) {
  const int u0 = std::clamp(static_cast<int>(std::floor(u)), 0, rgb.cols - 2);
  const int v0 = std::clamp(static_cast<int>(std::floor(v)), 0, rgb.rows - 2);
  const float a = std::clamp(u - u0, 0.f, 1.f), b = std::clamp(v - v0, 0.f, 1.f);
  auto at = [&](int x, int y) {
    const cv::Vec3b& c = rgb.at<cv::Vec3b>(y, x);
    return Eigen::Vector3f(c[0], c[1], c[2]);
  };
  return (1 - a) * (1 - b) * at(u0, v0) + a * (1 - b) * at(u0 + 1, v0) + (1 - a) * b * at(u0, v0 + 1) +
         a * b * at(u0 + 1, v0 + 1);
}

}  // namespace

ColorBlendMode parseColorBlendMode(const std::string& name) {
  if (name == "blend") return ColorBlendMode::kBlend;
  if (name == "nearest") return ColorBlendMode::kNearestView;
  if (name == "fused") return ColorBlendMode::kFused;
  throw InputError("colour mode '" + name + "' is not one of blend, nearest, fused");
}

std::string toString(ColorBlendMode mode) {
  switch (mode) {
    case ColorBlendMode::kBlend:
      return "blend";
    case ColorBlendMode::kNearestView:
      return "nearest";
    case ColorBlendMode::kFused:
      return "fused";
  }
  return "?";
}

void ViewColorBlender::compute(const std::vector<ColorView>& views, ViewCloud& vertices, ColorBlendStats* stats) const {
  ColorBlendStats local;
  local.vertices = vertices.size();
  if (parameters_.mode == ColorBlendMode::kFused) {
    local.unseen = vertices.size();
    if (stats) *stats = local;
    return;
  }
  std::vector<PreparedView> prepared;
  for (size_t k = 0; k < views.size(); ++k) {
    const ColorView& v = views[k];
    if (!v.frame || !v.frame->hasColor() || v.frame->depth.empty()) continue;
    v.frame->validate("colour view " + std::to_string(k));
    if (v.frame->rgb.cols < 2 || v.frame->rgb.rows < 2) continue;
    PreparedView p;
    p.frame = v.frame.get();
    const Eigen::Matrix3f r = v.pose.topLeftCorner<3, 3>().cast<float>();
    p.rotation_t = r.transpose();
    p.centre = v.pose.topRightCorner<3, 1>().cast<float>();
    prepared.push_back(p);
  }

  const float tol = parameters_.occlusion_tolerance;
  const int window = std::max(0, parameters_.edge_window);
  std::atomic<size_t> coloured{0}, unseen{0}, rejected{0}, occluded{0}, views_used{0};

  cv::parallel_for_(cv::Range(0, static_cast<int>(vertices.size())), [&](const cv::Range& range) {
    std::vector<Sample> samples;
    std::vector<std::pair<float, float>> channel;
    size_t my_coloured = 0, my_unseen = 0, my_rejected = 0, my_occluded = 0, my_views = 0;
    for (int i = range.start; i < range.end; ++i) {
      ViewPoint& vertex = vertices[i];
      const Eigen::Vector3f p(vertex.x, vertex.y, vertex.z);
      if (!p.allFinite()) {
        ++my_unseen;
        continue;
      }
      Eigen::Vector3f n(vertex.normal_x, vertex.normal_y, vertex.normal_z);
      const bool has_normal = n.allFinite() && n.norm() > 0.5f;
      if (has_normal) n.normalize();
      samples.clear();
      for (const PreparedView& view : prepared) {
        const RGBDFrame& f = *view.frame;
        const Eigen::Vector3f pc = view.rotation_t * (p - view.centre);
        if (!(pc.z() > 0.f)) continue;
        const float distance = pc.norm();
        // Viewing angle: the normal against the ray from the vertex to the camera.
        float cos_angle = 1.f;
        if (has_normal) {
          cos_angle = -(view.rotation_t * n).dot(pc) / distance;
          if (cos_angle < parameters_.min_cos) continue;
        }
        const Eigen::Vector2f uv = f.intrinsics.project(pc);
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        if (u - window < 0 || v - window < 0 || u + window >= f.width() || v + window >= f.height()) continue;
        // Shadow-map test against the view's own depth; the window keeps silhouette pixels out.
        const float d = f.depth.at<float>(v, u);
        if (!(std::abs(d - pc.z()) <= tol)) {
          if (std::isfinite(d)) ++my_occluded;
          continue;
        }
        // Neighbours may differ by the surface's own slope across the window, on top of the tolerance.
        const float slope = std::sqrt(std::max(0.f, 1.f - cos_angle * cos_angle)) / std::max(cos_angle, 0.05f);
        const float neighbour_tol = 2.f * tol + 1.5f * window * slope * pc.z() / static_cast<float>(f.intrinsics.fx);
        bool clean = true;
        for (int dy = -window; dy <= window && clean; ++dy) {
          const float* drow = f.depth.ptr<float>(v + dy);
          const uint8_t* mrow = f.hasMask() ? f.mask.ptr<uint8_t>(v + dy) : nullptr;
          for (int dx = -window; dx <= window; ++dx) {
            const float dd = drow[u + dx];
            if (!(std::abs(dd - pc.z()) <= neighbour_tol) || (mrow && mrow[u + dx] == 0)) {
              clean = false;
              break;
            }
          }
        }
        if (!clean) continue;
        const float footprint = parameters_.reference_distance / distance;
        const float weight = std::pow(cos_angle, parameters_.angle_power) * footprint * footprint;
        samples.push_back({bilinearRgb(f.rgb, uv.x(), uv.y()), weight});
      }
      if (samples.empty()) {
        ++my_unseen;
        continue;
      }
      Eigen::Vector3f colour;
      if (parameters_.mode == ColorBlendMode::kNearestView) {
        colour = std::max_element(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
                   return a.weight < b.weight;
                 })->rgb;
      } else {
        Eigen::Vector3f median;
        for (int c = 0; c < 3; ++c) {
          channel.clear();
          for (const Sample& s : samples) channel.emplace_back(s.rgb[c], s.weight);
          median[c] = weightedMedian(channel);
        }
        channel.clear();
        for (const Sample& s : samples) channel.emplace_back((s.rgb - median).norm(), s.weight);
        const float mad = weightedMedian(channel);
        // 1.4826 x MAD estimates sigma for Gaussian samples.
        const float limit = std::max(parameters_.outlier_floor, parameters_.outlier_k * 1.4826f * mad);
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        float total = 0.f;
        for (const Sample& s : samples) {
          if ((s.rgb - median).norm() > limit) {
            ++my_rejected;
            continue;
          }
          sum += s.weight * s.rgb;
          total += s.weight;
        }
        colour = total > 0.f ? Eigen::Vector3f(sum / total) : median;
      }
      vertex.r = static_cast<uint8_t>(std::clamp(std::lround(colour[0]), 0l, 255l));
      vertex.g = static_cast<uint8_t>(std::clamp(std::lround(colour[1]), 0l, 255l));
      vertex.b = static_cast<uint8_t>(std::clamp(std::lround(colour[2]), 0l, 255l));
      ++my_coloured;
      my_views += samples.size();
    }
    coloured += my_coloured, unseen += my_unseen, rejected += my_rejected, occluded += my_occluded;
    views_used += my_views;
  });
  local.coloured = coloured;
  local.unseen = unseen;
  local.rejected_samples = rejected;
  local.occluded_samples = occluded;
  local.mean_views = local.coloured ? static_cast<double>(views_used) / local.coloured : 0.0;
  if (stats) *stats = local;
}

}  // namespace kinect3d
