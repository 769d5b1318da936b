#include "cli/open3d_kinfu_baseline.h"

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

}  // namespace

KinfuBaselineResult open3dKinfuBaseline(const std::vector<RGBDFrame>& frames, const KinfuBaselineParameters& p) {
  const auto start = std::chrono::steady_clock::now();
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  KinfuBaselineResult result;
  if (frames.empty()) return result;
  for (const RGBDFrame& f : frames) {
    if (!f.hasColor()) throw InputError("KinectFusion baseline: a frame has no colour");
  }
  const CameraIntrinsics& k = frames[0].intrinsics;
  const open3d::camera::PinholeCameraIntrinsic intrinsic(k.width, k.height, k.fx, k.fy, k.cx, k.cy);
  open3d::pipelines::integration::ScalableTSDFVolume volume(p.voxel, p.truncation,
                                                            open3d::pipelines::integration::TSDFVolumeColorType::RGB8);
  open3d::pipelines::odometry::OdometryOption option({20, 10, 5}, p.depth_diff_max, 0.0, p.depth_max);
  std::shared_ptr<open3d::geometry::RGBDImage> previous;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity(), velocity = Eigen::Matrix4d::Identity();
  for (const RGBDFrame& f : frames) {
    open3d::geometry::Image color, depth;
    toOpen3d(f, &color, &depth);
    auto grey = open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1000.0, p.depth_max, true);
    auto rgbd = open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1000.0, p.depth_max, false);
    if (previous) {
      // Source = this frame, target = the previous one: the result maps this frame into the previous.
      const auto [ok, motion, info] = open3d::pipelines::odometry::ComputeRGBDOdometry(
          *grey, *previous, intrinsic, velocity, open3d::pipelines::odometry::RGBDOdometryJacobianFromHybridTerm(),
          option);
      (void)info;
      if (ok) {
        velocity = motion;
      } else {
        ++result.lost;  // keep the constant-velocity guess
      }
      pose = pose * velocity;
    }
    result.poses.push_back(pose);
    volume.Integrate(*rgbd, intrinsic, pose.inverse());
    previous = grey;
  }
  const auto mesh = volume.ExtractTriangleMesh();
  for (const Eigen::Vector3d& v : mesh->vertices_) result.vertices.push_back(v.cast<float>());
  result.triangles = mesh->triangles_.size();
  result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace kinect3d::cli
