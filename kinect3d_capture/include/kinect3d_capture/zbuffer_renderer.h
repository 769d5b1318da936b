#pragma once
// A CPU z-buffer rasteriser for the turntable simulator: renders triangle meshes into registered
// depth and colour images of a pinhole camera, plus the per-pixel quantities the depth sensor models
// need (which mesh was hit, angle of incidence, surface albedo).
//
// Written by hand rather than through OpenGL because the simulator must run headless on CI and in
// tests (no display, no GPU, no EGL/OSMesa in the package set), must be bit-for-bit deterministic
// across machines, and must give depth that is exact at the pixel centres (the ideal-sensor test
// checks back-projected points against the mesh to well under a millimetre). A scan-line z-buffer
// over a few tens of thousands of triangles at 640x480 takes milliseconds on one core.
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "kinect3d_capture/camera_intrinsics.h"
#include "kinect3d_capture/triangle_mesh.h"

namespace kinect3d {

struct RenderOptions {
  /// Point light position in the camera's optical frame (metres): a lamp just above the camera, as on
  /// a turntable rig where the lights stay with the camera while the object turns.
  Eigen::Vector3f light_position{0.0f, -0.25f, 0.0f};
  float ambient = 0.35f;  ///< Share of the albedo seen without direct light.
  float diffuse = 0.65f;  ///< Lambertian share, times cos(angle to the light).
  /// Triangles closer than this to the camera are clipped (metres).
  float near_plane = 0.05f;
};

struct RenderedImage {
  cv::Mat depth;          ///< CV_32FC1, metres along the optical axis at the pixel centre, NaN = nothing hit.
  cv::Mat rgb;            ///< CV_8UC3 RGB, shaded albedo (black where nothing was hit).
  cv::Mat mesh_index;     ///< CV_8UC1, index of the mesh hit (into the render() list), 255 = none.
  cv::Mat cos_incidence;  ///< CV_32FC1, |cos| of the angle between the surface normal and the viewing ray.
  cv::Mat albedo;         ///< CV_32FC1, luminance of the unshaded surface colour in [0, 1].
};

class ZBufferRenderer {
 public:
  explicit ZBufferRenderer(const CameraIntrinsics& intrinsics, const RenderOptions& options = {});

  /// Renders `meshes[k]` placed by `camera_from_mesh[k]` (mesh frame -> optical frame, REP 103).
  /// Depth is perspective-correct (1/z interpolated), so it is exact for the planar triangles.
  /// Colour comes from the texture (bilinear), else vertex colours, else the uniform colour.
  void render(const std::vector<const TriangleMesh*>& meshes, const std::vector<Eigen::Isometry3f>& camera_from_mesh,
              RenderedImage* out) const;

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  CameraIntrinsics intrinsics_;
  RenderOptions options_;
};

}  // namespace kinect3d
