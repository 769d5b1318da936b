// kinect3d simulate: a turntable scan of a built-in object or a mesh, written as a views folder with
// ground truth and, with --bag, as a rosbag of driver topics.
#include <chrono>
#include <cstdio>
#include <memory>

#include "cli/command.h"
#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "ros/bag_writer.h"

namespace kinect3d::cli {
namespace {

int runSimulate(int argc, char** argv) {
  TurntableSimulatorParams params;
  std::string out, object = "box", mesh_path, direction = "ccw", sensor = "kinect1", bag_path;
  double scale = 1.0;
  po::options_description options("simulate options");
  options.add_options()("out", po::value(&out)->required(), "views folder to write")(
      "object", po::value(&object)->default_value(object), "built-in object: box, mug, cylinder, plain-cylinder")(
      "mesh", po::value(&mesh_path), "PLY or OBJ mesh to scan instead of a built-in object")(
      "scale", po::value(&scale)->default_value(scale), "mesh units to metres (0.001 for a mesh in mm)")(
      "up", po::value(&params.up_axis)->default_value(params.up_axis), "mesh axis pointing up: x, y, z, -x, -y, -z")(
      "views", po::value(&params.views)->default_value(params.views), "views, evenly spaced over 360 degrees")(
      "distance", po::value(&params.distance)->default_value(params.distance), "camera to object centre (m)")(
      "elevation", po::value(&params.elevation_deg)->default_value(params.elevation_deg),
      "camera elevation above the turntable plane (degrees)")(
      "start-angle", po::value(&params.start_angle_deg)->default_value(params.start_angle_deg),
      "turntable angle of view 0 (degrees)")("direction", po::value(&direction)->default_value(direction),
                                             "turntable direction seen from above: cw or ccw")(
      "sensor", po::value(&sensor)->default_value(sensor), "depth sensor model: kinect1, kinect2 or ideal")(
      "seed", po::value(&params.seed)->default_value(params.seed), "noise seed (same seed, same images)")(
      "plain", po::bool_switch(&params.plain),
      "render the object untextured, in one colour (no print, no vertex colours)")(
      "bag", po::value(&bag_path), "also write a rosbag with the driver topics and /tf_static");
  po::positional_options_description positionals;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "simulate --out DIR [--object NAME | --mesh FILE --scale S --up AXIS] [--views N] "
                    "[--distance M] [--elevation DEG] [--start-angle DEG] [--direction cw|ccw] "
                    "[--sensor kinect1|kinect2|ideal] [--seed S] [--plain] [--bag FILE]",
                    options, positionals, &vm)) {
    return 0;
  }
  if (direction != "cw" && direction != "ccw")
    throw InputError("--direction must be cw or ccw, not '" + direction + "'");
  params.clockwise = direction == "cw";
  params.sensor = parseDepthSensorType(sensor);
  if (!(scale > 0.0)) throw InputError("--scale must be > 0");

  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = mesh_path.empty() ? makeBuiltinObject(object) : loadMesh(mesh_path, scale);
  const std::string what = (mesh_path.empty() ? "built-in " + object : mesh_path) + (params.plain ? ", plain" : "");
  const TurntableSimulator simulator(mesh, params);

  std::unique_ptr<DriverBagWriter> bag;
  if (!bag_path.empty()) bag = std::make_unique<DriverBagWriter>(bag_path, params.first_stamp);
  const SimulatedScanSummary summary = writeSimulatedScan(simulator, out, [&](const SimulatedView& view) {
    if (bag) bag->write(view.frame);
  });
  if (bag) bag->close();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const CameraIntrinsics& k = summary.intrinsics;
  Eigen::Vector3f lo, hi;
  mesh.bounds(&lo, &hi);
  std::printf("simulated %zu views of %s (%zu triangles, %.3f x %.3f x %.3f m) in %.1f s\n", summary.views,
              what.c_str(), mesh.triangles.size(), hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z(), seconds);
  std::printf("  sensor:      %s, %dx%d, fx %.1f fy %.1f cx %.1f cy %.1f\n", toString(params.sensor).c_str(), k.width,
              k.height, k.fx, k.fy, k.cx, k.cy);
  std::printf("  turntable:   distance %.3f m, elevation %.1f deg, start %.1f deg, %s, step %.2f deg, seed %llu\n",
              params.distance, params.elevation_deg, params.start_angle_deg, direction.c_str(), 360.0 / params.views,
              static_cast<unsigned long long>(params.seed));
  std::printf("  depth range: %.3f - %.3f m; hole fraction %.1f %% of the image, %.1f %% of the object\n",
              summary.min_depth, summary.max_depth, 100.0 * summary.mean_hole_fraction,
              100.0 * summary.mean_object_hole_fraction);
  std::printf("wrote %s:\n", out.c_str());
  std::printf("  camera.yaml            camera_info (%s)\n", k.camera_name.c_str());
  std::printf("  rgb/, depth/           %zu views (colour PNG, 16-bit depth in mm, 0 = no depth)\n", summary.views);
  std::printf("  gt_mask/               ground-truth object masks (255 = object)\n");
  std::printf("  poses.txt              ground-truth camera poses, view -> object (view 0's optical frame), TUM\n");
  std::printf("  reference.ply          object surface in the object frame, metres (%zu vertices)\n",
              simulator.referenceMesh().vertices.size());
  if (bag) {
    std::printf("wrote %s: %zu frames on %s, %s (16UC1), their camera_info, /tf_static\n", bag->path().c_str(),
                bag->written(), bag->rgbTopic().c_str(), bag->depthTopic().c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_COMMAND("simulate", "render a turntable scan (views folder with ground truth, optional bag)", runSimulate);

}  // namespace kinect3d::cli
