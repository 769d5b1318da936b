#include "cli/open3d_kinfu_baseline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/pipelines/odometry/Odometry.h>
#include <open3d/utility/Logging.h>

#include "kinect3d_capture/error.h"

namespace kinect3d::cli {
namespace {

/// Open3D images of one frame: colour (RGB8) and depth (uint16 mm, 0 outside the mask or invalid).
void toOpen3d(const RGBDFrame& f, open3d::geometry::Image* color, open3d::geometry::Image* depth) {
  color->Prepare(f.width(), f.height(), 3, 1);
  depth->Prepare(f.width(), f.height(), 1, 2);
  for (int v = 0; v < f.height(); ++v) {
    const cv::Vec3b* rgb = f.rgb.ptr<cv::Vec3b>(v);
    const float* d = f.depth.ptr<float>(v);
    const uint8_t* m = f.hasMask() ? f.mask.ptr<uint8_t>(v) : nullptr;
    for (int u = 0; u < f.width(); ++u) {
      uint8_t* c = color->PointerAt<uint8_t>(u, v, 0);
      c[0] = rgb[u][0], c[1] = rgb[u][1], c[2] = rgb[u][2];
      const bool ok = std::isfinite(d[u]) && d[u] > 0 && (!m || m[u]);
      *depth->PointerAt<uint16_t>(u, v) = ok ? static_cast<uint16_t>(std::lround(d[u] * 1000.0)) : 0;
    }
  }
}

/// Open3D's scalable TSDF volume of the baseline: integrate masked frames at poses, then marching cubes.
class Fusion {
 public:
  Fusion(const CameraIntrinsics& k, const KinfuBaselineParameters& p)
      : p_(p),
        intrinsic_(k.width, k.height, k.fx, k.fy, k.cx, k.cy),
        volume_(p.voxel, p.truncation, open3d::pipelines::integration::TSDFVolumeColorType::RGB8) {}

  const open3d::camera::PinholeCameraIntrinsic& intrinsic() const { return intrinsic_; }

  /// The frame's grey (odometry) and colour (integration) RGB-D images.
  struct Images {
    std::shared_ptr<open3d::geometry::RGBDImage> grey, colour;
  };
  Images images(const RGBDFrame& f) const {
    open3d::geometry::Image color, depth;
    toOpen3d(f, &color, &depth);
    return {open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1000.0, p_.depth_max, true),
            open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1000.0, p_.depth_max, false)};
  }

  /// Integrates a frame's colour image at `pose` (view -> first view).
  void integrate(const Images& images, const Eigen::Matrix4d& pose) {
    volume_.Integrate(*images.colour, intrinsic_, pose.inverse());
  }

  void extract(KinfuBaselineResult* result) {
    const auto mesh = volume_.ExtractTriangleMesh();
    if (p_.min_component_fraction > 0 && !mesh->triangles_.empty()) {
      const auto [cluster, triangles, area] = mesh->ClusterConnectedTriangles();
      (void)area;
      const size_t largest = *std::max_element(triangles.begin(), triangles.end());
      std::vector<bool> drop(cluster.size());
      for (size_t t = 0; t < cluster.size(); ++t)
        drop[t] = static_cast<double>(triangles[cluster[t]]) < p_.min_component_fraction * largest;
      const size_t before = mesh->vertices_.size();
      mesh->RemoveTrianglesByMask(drop);
      mesh->RemoveUnreferencedVertices();
      result->dropped_vertices = before - mesh->vertices_.size();
    }
    for (const Eigen::Vector3d& v : mesh->vertices_) result->vertices.push_back(v.cast<float>());
    result->triangles = mesh->triangles_.size();
  }

 private:
  KinfuBaselineParameters p_;
  open3d::camera::PinholeCameraIntrinsic intrinsic_;
  open3d::pipelines::integration::ScalableTSDFVolume volume_;
};

void checkColour(const std::vector<RGBDFrame>& frames) {
  for (const RGBDFrame& f : frames) {
    if (!f.hasColor()) throw InputError("KinectFusion baseline: a frame has no colour");
  }
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

KinfuBaselineResult open3dKinfuBaseline(const std::vector<RGBDFrame>& frames, const KinfuBaselineParameters& p) {
  const auto start = std::chrono::steady_clock::now();
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  KinfuBaselineResult result;
  if (frames.empty()) return result;
  checkColour(frames);
  Fusion fusion(frames[0].intrinsics, p);
  open3d::pipelines::odometry::OdometryOption option({20, 10, 5}, p.depth_diff_max, 0.0, p.depth_max);
  std::shared_ptr<open3d::geometry::RGBDImage> previous;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity(), velocity = Eigen::Matrix4d::Identity();
  for (const RGBDFrame& f : frames) {
    const Fusion::Images images = fusion.images(f);
    if (previous) {
      // Source = this frame, target = the previous one: the result maps this frame into the previous.
      const auto [ok, motion, info] = open3d::pipelines::odometry::ComputeRGBDOdometry(
          *images.grey, *previous, fusion.intrinsic(), velocity,
          open3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm(), option);
      (void)info;
      if (ok) {
        velocity = motion;
      } else {
        ++result.lost;  // keep the constant-velocity guess
      }
      pose = pose * velocity;
    }
    result.poses.push_back(pose);
    fusion.integrate(images, pose);
    previous = images.grey;
  }
  fusion.extract(&result);
  result.milliseconds = millisecondsSince(start);
  return result;
}

KinfuBaselineResult open3dTsdfFusion(const std::vector<RGBDFrame>& frames, const std::vector<Eigen::Matrix4d>& poses,
                                     const KinfuBaselineParameters& p) {
  const auto start = std::chrono::steady_clock::now();
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  if (poses.size() != frames.size())
    throw InputError("TSDF fusion: " + std::to_string(frames.size()) + " frames but " + std::to_string(poses.size()) +
                     " poses");
  KinfuBaselineResult result;
  if (frames.empty()) return result;
  checkColour(frames);
  Fusion fusion(frames[0].intrinsics, p);
  for (size_t i = 0; i < frames.size(); ++i) fusion.integrate(fusion.images(frames[i]), poses[i]);
  result.poses = poses;
  fusion.extract(&result);
  result.milliseconds = millisecondsSince(start);
  return result;
}

}  // namespace kinect3d::cli
