#include "kinect3d_capture/turntable_simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <opencv2/core/utility.hpp>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/trajectory.h"
#include "kinect3d_capture/views_folder.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Rotation taking the mesh's `up` axis to +z.
Eigen::Matrix3f upRotation(const std::string& up) {
  const bool negative = !up.empty() && up[0] == '-';
  const std::string axis = negative ? up.substr(1) : up;
  Eigen::Vector3f from;
  if (axis == "x") {
    from = Eigen::Vector3f::UnitX();
  } else if (axis == "y") {
    from = Eigen::Vector3f::UnitY();
  } else if (axis == "z") {
    from = Eigen::Vector3f::UnitZ();
  } else {
    throw InputError("unknown up axis '" + up + "' (expected x, y, z, -x, -y or -z)");
  }
  if (negative) from = -from;
  return Eigen::Quaternionf::FromTwoVectors(from, Eigen::Vector3f::UnitZ()).toRotationMatrix();
}

/// A tessellated rectangle o + s a + t b; uniform colour.
void addQuad(TriangleMesh* m, const Eigen::Vector3f& o, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const int base = static_cast<int>(m->vertices.size());
  m->vertices.insert(m->vertices.end(), {o, o + a, o + a + b, o + b});
  m->triangles.emplace_back(base, base + 1, base + 2);
  m->triangles.emplace_back(base, base + 2, base + 3);
}

/// The turntable: a disc of `radius` with its top at z = 0, `height` thick.
TriangleMesh makeTurntable(float radius, float height) {
  TriangleMesh m;
  const int n = 96;
  m.vertices.emplace_back(0.0f, 0.0f, 0.0f);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    const float x = radius * static_cast<float>(std::cos(a)), y = radius * static_cast<float>(std::sin(a));
    m.vertices.emplace_back(x, y, 0.0f);
    m.vertices.emplace_back(x, y, -height);
  }
  for (int i = 0; i < n; ++i) {
    const int top = 1 + 2 * i, bottom = top + 1, top_next = 1 + 2 * ((i + 1) % n), bottom_next = top_next + 1;
    m.triangles.emplace_back(0, top, top_next);
    m.triangles.emplace_back(top, bottom, bottom_next);
    m.triangles.emplace_back(top, bottom_next, top_next);
  }
  m.uniform_color = Eigen::Vector3f(0.16f, 0.52f, 0.22f);
  return m;
}

std::string viewStem(size_t i) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06zu", i);
  return buf;
}

/// Pixels of `mask` whose depth is NaN (cv::compare does not flag NaN, so count by hand).
int countHolesInMask(const cv::Mat& depth, const cv::Mat& mask) {
  int holes = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    const uint8_t* m = mask.ptr<uint8_t>(v);
    for (int u = 0; u < depth.cols; ++u) holes += m[u] && std::isnan(d[u]);
  }
  return holes;
}

uint64_t viewSeed(uint64_t seed, size_t view) {
  uint64_t x = seed * 0x9e3779b97f4a7c15ULL + view + 1;
  x = (x ^ (x >> 31)) * 0xbf58476d1ce4e5b9ULL;
  return x ^ (x >> 29);
}

}  // namespace

TurntableSimulator::TurntableSimulator(const TriangleMesh& object, const TurntableSimulatorParams& params)
    : params_(params),
      intrinsics_(sensorIntrinsics(params.sensor)),
      renderer_(intrinsics_, params.render_options),
      sensor_(params.sensor, intrinsics_, params.sensor_params) {
  if (object.vertices.empty() || object.triangles.empty()) throw InputError("turntable simulator: the mesh is empty");
  if (params_.views < 1) throw InputError("turntable simulator: views must be >= 1");
  if (!(params_.distance > 0.0)) throw InputError("turntable simulator: distance must be > 0");
  if (params_.elevation_deg <= -90.0 || params_.elevation_deg >= 90.0) {
    throw InputError("turntable simulator: elevation must be between -90 and 90 degrees");
  }

  // Stand the object upright, footprint centred on the axis, lowest point on the turntable.
  Eigen::Isometry3f up = Eigen::Isometry3f::Identity();
  up.linear() = upRotation(params_.up_axis);
  object_ = object.transformed(up);
  Eigen::Vector3f lo, hi;
  object_.bounds(&lo, &hi);
  const Eigen::Vector3f shift(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, -lo.z());
  for (auto& v : object_.vertices) v += shift;
  if (params_.plain) {
    object_.vertex_colors.clear();
    object_.texture.release();
    object_.corner_uvs.clear();
    object_.plain = true;
  }
  applyProceduralTexture(&object_, 1);  // the seed varies the noise, not the object's look

  float footprint = 0.0f;
  for (const auto& v : object_.vertices) footprint = std::max(footprint, v.head<2>().norm());
  const float radius =
      params_.turntable_radius > 0 ? static_cast<float>(params_.turntable_radius) : std::max(0.08f, 1.2f * footprint);
  turntable_ = makeTurntable(radius, static_cast<float>(params_.turntable_height));

  // Backdrop, fixed to the camera rig: a green floor at the turntable's base and a green screen behind.
  const float floor_z = -static_cast<float>(params_.turntable_height);
  const float screen_y = static_cast<float>(params_.screen_distance);
  const float reach = 4.0f;
  addQuad(&backdrop_, {-reach, -reach, floor_z}, {2 * reach, 0, 0}, {0, reach + screen_y, 0});
  addQuad(&backdrop_, {-reach, screen_y, floor_z}, {0, 0, reach}, {2 * reach, 0, 0});
  backdrop_.uniform_color = Eigen::Vector3f(0.20f, 0.62f, 0.26f);

  reference_ = object_.transformed((cameraFromTable() * tableFromObject(0)).cast<float>());
}

double TurntableSimulator::turntableAngleDeg(size_t i) const {
  const double step = 360.0 / params_.views;
  return params_.start_angle_deg + (params_.clockwise ? -1.0 : 1.0) * step * static_cast<double>(i);
}

Eigen::Isometry3d TurntableSimulator::tableFromObject(size_t i) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(turntableAngleDeg(i) * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d TurntableSimulator::cameraFromTable() const {
  // The camera looks at the object's mid-height on the axis from `distance`, `elevation` above the
  // turntable plane, from the -y side (the screen is at +y). Optical frame: z forward, x right, y down.
  Eigen::Vector3f lo, hi;
  object_.bounds(&lo, &hi);
  const Eigen::Vector3d target(0.0, 0.0, 0.5 * hi.z());
  const double e = params_.elevation_deg * kPi / 180.0;
  const Eigen::Vector3d position = target + params_.distance * Eigen::Vector3d(0.0, -std::cos(e), std::sin(e));
  const Eigen::Vector3d forward = (target - position).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d table_from_camera = Eigen::Isometry3d::Identity();
  table_from_camera.linear() << right, down, forward;
  table_from_camera.translation() = position;
  return table_from_camera.inverse();
}

Eigen::Isometry3d TurntableSimulator::groundTruthPose(size_t i) const {
  // object = optical frame of view 0; camera_i -> object = (C T_0) (C T_i)^-1 with C = camera <- table.
  const Eigen::Isometry3d camera_from_table = cameraFromTable();
  return (camera_from_table * tableFromObject(0)) * (camera_from_table * tableFromObject(i)).inverse();
}

RenderedImage TurntableSimulator::renderIdeal(size_t i) const {
  if (i >= size()) throw InputError("turntable simulator: view " + std::to_string(i) + " out of range");
  const Eigen::Isometry3d camera_from_table = cameraFromTable();
  const Eigen::Isometry3f camera_from_object = (camera_from_table * tableFromObject(i)).cast<float>();
  RenderedImage image;
  renderer_.render({&object_, &turntable_, &backdrop_},
                   {camera_from_object, camera_from_object, camera_from_table.cast<float>()}, &image);
  return image;
}

SimulatedView TurntableSimulator::renderView(size_t i) const {
  const RenderedImage ideal = renderIdeal(i);
  SimulatedView view;
  sensor_.measure(ideal, viewSeed(params_.seed, i), &view.frame.depth, &view.frame.rgb);
  view.frame.intrinsics = intrinsics_;
  view.frame.view_id = static_cast<uint32_t>(i);
  view.frame.stamp = params_.first_stamp + params_.stamp_step * static_cast<double>(i);
  view.frame.steps.push_back("simulate:" + toString(params_.sensor));
  view.pose = groundTruthPose(i);
  view.gt_mask = ideal.mesh_index == 0;
  return view;
}

SimulatedScanSummary writeSimulatedScan(const TurntableSimulator& simulator, const std::string& dir,
                                        const std::function<void(const SimulatedView&)>& on_view) {
  ViewsFolderWriter writer(dir, simulator.intrinsics());
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root / "gt_mask", ec);
  if (ec) throw InputError(dir + "/gt_mask: cannot create folder (" + ec.message() + ")");

  SimulatedScanSummary summary;
  summary.dir = dir;
  summary.intrinsics = simulator.intrinsics();
  summary.min_depth = std::numeric_limits<double>::infinity();
  summary.max_depth = -std::numeric_limits<double>::infinity();
  std::vector<StampedPose> poses;

  // Views render in parallel in batches (renderView is const and deterministic per view) and are
  // written in order.
  const size_t n = simulator.size();
  const size_t batch = std::max<size_t>(2, static_cast<size_t>(std::max(1, cv::getNumThreads())) * 2);
  for (size_t first = 0; first < n; first += batch) {
    const size_t count = std::min(batch, n - first);
    std::vector<SimulatedView> views(count);
    cv::parallel_for_(cv::Range(0, static_cast<int>(count)), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k) views[k] = simulator.renderView(first + k);
    });
    for (const SimulatedView& view : views) {
      writer.write(view.frame);
      writeImage((root / "gt_mask" / (viewStem(view.frame.view_id) + ".png")).string(), view.gt_mask);
      poses.push_back({view.frame.stamp, view.pose});
      summary.mean_hole_fraction += holeFraction(view.frame.depth) / n;
      const int object_pixels = cv::countNonZero(view.gt_mask);
      if (object_pixels > 0) {
        summary.mean_object_hole_fraction +=
            static_cast<double>(countHolesInMask(view.frame.depth, view.gt_mask)) / object_pixels / n;
      }
      double lo, hi;
      depthRange(view.frame.depth, &lo, &hi);
      if (!std::isnan(lo)) {
        summary.min_depth = std::min(summary.min_depth, lo);
        summary.max_depth = std::max(summary.max_depth, hi);
      }
      if (on_view) on_view(view);
    }
  }
  writer.writePoses(poses);
  saveMeshPly((root / "reference.ply").string(), simulator.referenceMesh());
  summary.views = writer.written();
  summary.files = {"camera.yaml", "rgb/", "depth/", "gt_mask/", "poses.txt", "reference.ply"};
  return summary;
}

}  // namespace kinect3d
