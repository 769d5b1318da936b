#pragma once
// The turntable simulator (issue 2, item 6): an object standing on a green turntable in front of a
// green screen, seen by a fixed RGB-D camera while the turntable turns through 360 degrees in N even
// steps, with Kinect v1 / v2 / ideal depth (depth_sensor_model.h), exact ground-truth poses and the
// reference surface.
//
// Frames: `object` is the model's fixed frame = the optical frame of view 0 (DESIGN.md section 2).
// groundTruthPose(i) is camera i's optical frame -> object (view 0 = identity), the convention of
// poses.txt and trajectory.h. referenceMesh() is the object surface in `object`, metres.
//
// Colour: a mesh's own vertex colours or texture when it has them; otherwise the procedural print of
// builtin_objects.h box-mapped onto it (applyProceduralTexture), so SIFT has something to match.
// With `plain`, any object is rendered untextured instead: its one uniform colour, nothing for SIFT.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "kinect3d_capture/depth_sensor_model.h"
#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_capture/zbuffer_renderer.h"

namespace kinect3d {

struct TurntableSimulatorParams {
  int views = 24;                ///< Views evenly spaced over 360 degrees.
  double distance = 0.8;         ///< Camera to the object's centre on the turntable axis (m).
  double elevation_deg = 20.0;   ///< Camera above the turntable plane, looking down at the object.
  double start_angle_deg = 0.0;  ///< Turntable angle of view 0.
  bool clockwise = false;        ///< Turntable direction seen from above (false = counter-clockwise).
  DepthSensorType sensor = DepthSensorType::kKinect1;
  uint64_t seed = 1;  ///< Noise seed; the same seed gives the same images.
  /// Which axis of the mesh points up: "x", "y", "z", "-x", "-y", "-z" (the Stanford bunny is "y").
  std::string up_axis = "z";
  double turntable_radius = 0.0;   ///< 0 = 1.2 x the object's footprint radius, at least 0.08 m.
  double turntable_height = 0.02;  ///< Height of the turntable disc above the green floor (m).
  double screen_distance = 0.45;   ///< Green screen behind the turntable axis (m).
  double first_stamp = 1.0;        ///< Stamp of view 0 (s); views follow every stamp_step seconds.
  double stamp_step = 1.0;
  /// Render the object untextured: its vertex colours and texture are dropped and no procedural print
  /// is painted, so it shows only its uniform colour under the lamp's shading (what a plain, unprinted
  /// object gives; the same geometry as the textured scan).
  bool plain = false;
  DepthSensorParams sensor_params;
  RenderOptions render_options;
};

/// One simulated view: what the camera gives (frame.mask is empty: segmentation has to find the
/// object itself) plus the ground truth.
struct SimulatedView {
  RGBDFrame frame;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< View optical frame -> object.
  cv::Mat gt_mask;  ///< CV_8UC1, 255 where the object (not turntable or screen) is the visible surface.
};

class TurntableSimulator {
 public:
  /// Places `object` (mesh units already metres) upright on the turntable: `up_axis` becomes up, the
  /// footprint is centred on the axis and the lowest point rests on the turntable. Meshes without
  /// colour get the procedural texture. Throws InputError on an empty mesh or bad parameters
  /// (views < 1, distance <= 0, unknown up axis).
  TurntableSimulator(const TriangleMesh& object, const TurntableSimulatorParams& params = {});

  size_t size() const { return static_cast<size_t>(params_.views); }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const TurntableSimulatorParams& params() const { return params_; }

  /// Renders view i (0 <= i < size()); thread-safe, deterministic for params().seed.
  SimulatedView renderView(size_t i) const;
  /// Renders view i without sensor effects (for tests and for noise figures).
  RenderedImage renderIdeal(size_t i) const;
  /// Camera i's optical frame -> object (view 0 = identity).
  Eigen::Isometry3d groundTruthPose(size_t i) const;
  /// Turntable angle of view i in degrees.
  double turntableAngleDeg(size_t i) const;
  /// The object surface in the `object` frame (metres).
  const TriangleMesh& referenceMesh() const { return reference_; }

 private:
  Eigen::Isometry3d cameraFromTable() const;
  Eigen::Isometry3d tableFromObject(size_t i) const;

  TurntableSimulatorParams params_;
  CameraIntrinsics intrinsics_;
  TriangleMesh object_;     ///< In the turntable frame at angle 0 (z up, base at z = 0).
  TriangleMesh turntable_;  ///< Turns with the object.
  TriangleMesh backdrop_;   ///< Green floor and screen, fixed to the camera.
  TriangleMesh reference_;  ///< object_ in the `object` frame.
  ZBufferRenderer renderer_;
  DepthSensorModel sensor_;
};

struct SimulatedScanSummary {
  std::string dir;
  size_t views = 0;
  CameraIntrinsics intrinsics;
  double mean_hole_fraction = 0.0;         ///< Over the whole image, mean over views.
  double mean_object_hole_fraction = 0.0;  ///< Inside the ground-truth mask, mean over views.
  double min_depth = 0.0, max_depth = 0.0;
  std::vector<std::string> files;  ///< Top-level items written (folders and files).
};

/// Writes the scan as a views folder (DESIGN.md section 4): camera.yaml, rgb/, depth/ (16-bit mm),
/// gt_mask/ (ground-truth object masks, deliberately not mask/ so readers do not take them as a
/// segmentation), poses.txt (ground truth, view -> object) and reference.ply (metres, `object`
/// frame). `on_view` is called for each view in order (e.g. to also write a bag).
SimulatedScanSummary writeSimulatedScan(const TurntableSimulator& simulator, const std::string& dir,
                                        const std::function<void(const SimulatedView&)>& on_view = {});

}  // namespace kinect3d
