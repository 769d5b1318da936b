#pragma once
// What the turntable benchmarks (`kinect3d bench registration`, `kinect3d bench alignment`) share: the
// objects they scan -- the built-ins and the shared meshes, each with its units and up axis -- and a
// simulated scan of one with its ground truth and ground-truth masks (the benchmarks measure
// registration and alignment, not segmentation), and the views denoised as `kinect3d reconstruct` denoises
// them before registration.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_denoise/depth_denoiser.h"
#include "kinect3d_modeling/reconstruction_pipeline.h"

namespace kinect3d::cli {

struct BenchObject {
  std::string name;
  TriangleMesh mesh;          ///< Metres.
  std::string up_axis = "z";  ///< TurntableSimulatorParams::up_axis.
};

/// A mesh of the shared data folder (DIR/file) with what the simulator needs to stand it up.
struct SharedMeshSpec {
  std::string name, file, up_axis;
  double scale = 1.0;
};

/// The shared meshes the benchmarks know (../shared/data/meshes, MANIFEST.md): the Stanford bunny and
/// dragon (metres, y up) and every LINEMOD model linemod/obj_*.ply (millimetres, z up), named by stem.
inline std::vector<SharedMeshSpec> sharedMeshes(const std::string& dir) {
  std::vector<SharedMeshSpec> specs = {{"bunny", "bun_zipper.ply", "y", 1.0},
                                       {"dragon", "dragon_vrip_res4.obj", "y", 1.0}};
  namespace fs = std::filesystem;
  std::vector<std::string> linemod;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(dir) / "linemod", ec)) {
    const std::string stem = entry.path().stem().string(), ext = entry.path().extension().string();
    if (ext == ".ply" && stem.rfind("obj_", 0) == 0) linemod.push_back(stem);
  }
  std::sort(linemod.begin(), linemod.end());
  for (const std::string& stem : linemod) specs.push_back({stem, "linemod/" + stem + ".ply", "z", 0.001});
  return specs;
}

/// The objects named in `names` (comma-separated by the caller): built-ins (box, mug, cylinder,
/// plain-cylinder), the shared meshes of sharedMeshes(meshes_dir) by name ("bunny", "dragon",
/// "obj_000001", ...), "meshes" for every shared mesh found and "all" for the built-ins and every shared
/// mesh. A shared mesh whose file is absent is skipped with a message (the benchmark runs without the
/// shared data); an unknown name is an InputError listing the known ones.
inline std::vector<BenchObject> loadBenchObjects(const std::vector<std::string>& names, const std::string& meshes_dir,
                                                 const std::string& who) {
  const std::vector<SharedMeshSpec> shared = sharedMeshes(meshes_dir);
  const std::vector<std::string> builtins = builtinObjectNames();
  std::vector<std::string> wanted;
  for (const std::string& name : names) {
    if (name == "all" || name == "meshes") {
      if (name == "all") wanted.insert(wanted.end(), builtins.begin(), builtins.end());
      for (const SharedMeshSpec& s : shared) wanted.push_back(s.name);
    } else {
      wanted.push_back(name);
    }
  }
  std::vector<BenchObject> objects;
  for (const std::string& name : wanted) {
    if (std::any_of(objects.begin(), objects.end(), [&](const BenchObject& o) { return o.name == name; })) continue;
    if (std::find(builtins.begin(), builtins.end(), name) != builtins.end()) {
      objects.push_back({name, makeBuiltinObject(name), "z"});
      continue;
    }
    const auto spec =
        std::find_if(shared.begin(), shared.end(), [&](const SharedMeshSpec& s) { return s.name == name; });
    if (spec == shared.end()) {
      if (name.rfind("obj_", 0) == 0) {  // a LINEMOD model this copy of the data does not have
        std::fprintf(stderr, "%s: %s/linemod/%s.ply not found, skipping %s\n", who.c_str(), meshes_dir.c_str(),
                     name.c_str(), name.c_str());
        continue;
      }
      std::string known;
      for (const auto& b : builtins) known += b + ", ";
      for (const auto& s : shared) known += s.name + ", ";
      throw InputError(who + ": unknown object '" + name + "' (known: " + known + "meshes, all)");
    }
    const std::string path = meshes_dir + "/" + spec->file;
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "%s: %s not found, skipping %s\n", who.c_str(), path.c_str(), name.c_str());
      continue;
    }
    objects.push_back({name, loadMesh(path, spec->scale), spec->up_axis});
  }
  return objects;
}

/// A simulated turntable scan: the camera's frames with their ground-truth masks as masks, view ids in
/// order, and the ground truth.
struct BenchScan {
  std::vector<RGBDFrame> frames;
  std::vector<Eigen::Matrix4d> truth;  ///< View -> object (view 0 = identity).
  TriangleMesh reference;              ///< The object surface in `object` (TurntableSimulator::referenceMesh).
};

/// Renders every view of `object` on the turntable of `params` (its up_axis is the object's).
inline BenchScan simulateBenchScan(const BenchObject& object, TurntableSimulatorParams params) {
  params.up_axis = object.up_axis;
  const TurntableSimulator simulator(object.mesh, params);
  BenchScan scan;
  scan.reference = simulator.referenceMesh();
  for (size_t i = 0; i < simulator.size(); ++i) {
    SimulatedView view = simulator.renderView(i);
    view.frame.mask = view.gt_mask;
    view.frame.view_id = static_cast<uint32_t>(i);
    scan.truth.push_back(view.pose.matrix());
    scan.frames.push_back(std::move(view.frame));
  }
  return scan;
}

/// Every view of `scan` through the stages `kinect3d reconstruct` runs before registration
/// (ReconstructionPipeline::prepare): the ground-truth masks are kept (segmentation auto segments only views
/// without one), depth denoised by `method` (kNone: the views stay as simulated), no super-resolution. The
/// views replace the simulated ones, so registration, the baselines and the model's fusion all see the
/// denoised views (reconstruct's default --fusion-frames denoised). A view a stage refuses is an InputError
/// naming it.
inline void denoiseBenchScan(BenchScan& scan, DenoiseMethod method, const std::string& who) {
  if (method == DenoiseMethod::kNone) return;
  ReconstructionPipelineParameters params;
  params.segmentation = SegmentationMode::kAuto;
  params.denoiser.method = method;
  params.superres.factor = 1;
  params.kept_frame = KeptFrame::kNone;
  const ReconstructionPipeline pipeline(params);
  for (RGBDFrame& frame : scan.frames) {
    PreparedView prepared;
    pipeline.prepare(frame, prepared);
    if (prepared.failed) {
      throw InputError(who + ": view " + std::to_string(frame.view_id) + " (denoise " + toString(method) +
                       "): " + prepared.outcome.status);
    }
    frame = std::move(prepared.frame);
  }
}

}  // namespace kinect3d::cli
