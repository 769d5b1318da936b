#pragma once
// The objects of `kinect3d experiment` and `kinect3d evaluate --self-test`: the thesis' own objects as the
// simulator's built-ins (biscuit box = box, mug, nut container = cylinder) and the shared laser-scanned meshes
// (/work/shared/data/meshes: the Stanford bunny and dragon, metres, y up; the LINEMOD objects, millimetres,
// z up), each loaded once.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/triangle_mesh.h"

namespace kinect3d::cli {

struct ExperimentObject {
  std::string name;
  TriangleMesh mesh;  ///< metres
  std::string up_axis = "z";
  bool laser_scan = false;  ///< A scanned mesh (dense vertices), not a built-in.
};

/// `<repo>/../shared/data/meshes` as the tests find it, else the path relative to the working folder.
inline std::string defaultSelfTestMeshes() {
  for (const char* candidate : {"/work/shared/data/meshes", "../shared/data/meshes"}) {
    if (std::filesystem::is_directory(candidate)) return candidate;
  }
  return "../shared/data/meshes";
}

/// Names in `wanted` (comma-separated; "all" = every built-in thesis object and every shared mesh found,
/// "shared" = the shared meshes only): box, mug, cylinder, bunny, dragon, linemod01 ... Unknown names are an
/// InputError; shared meshes that are absent are skipped with a message.
inline std::vector<ExperimentObject> loadExperimentObjects(const std::string& wanted, const std::string& meshes_dir) {
  struct Shared {
    std::string name, file, up;
    double scale;
  };
  std::vector<Shared> shared = {{"bunny", "bun_zipper.ply", "y", 1.0}, {"dragon", "dragon_vrip_res4.obj", "y", 1.0}};
  for (const char* id : {"01", "05", "06", "08", "09", "10"}) {
    shared.push_back({std::string("linemod") + id, std::string("linemod/obj_0000") + id + ".ply", "z", 0.001});
  }
  std::vector<std::string> names;
  std::string item;
  for (std::stringstream list(wanted); std::getline(list, item, ',');) {
    if (item == "all" || item == "builtin") {
      for (const char* b : {"box", "mug", "cylinder"}) names.push_back(b);
    }
    if (item == "all" || item == "shared") {
      for (const Shared& s : shared) names.push_back(s.name);
    }
    if (item != "all" && item != "shared" && item != "builtin" && !item.empty()) names.push_back(item);
  }
  std::vector<ExperimentObject> objects;
  for (const std::string& name : names) {
    const auto builtins = builtinObjectNames();
    if (std::find(builtins.begin(), builtins.end(), name) != builtins.end()) {
      objects.push_back({name, makeBuiltinObject(name), "z", false});
      continue;
    }
    const auto s = std::find_if(shared.begin(), shared.end(), [&](const Shared& x) { return x.name == name; });
    if (s == shared.end()) {
      throw InputError("object '" + name +
                       "' is not a built-in (box, mug, cylinder, plain-cylinder) or a shared mesh "
                       "(bunny, dragon, linemod01, 05, 06, 08, 09, 10)");
    }
    const std::string path = meshes_dir + "/" + s->file;
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "note: %s not found, skipping %s\n", path.c_str(), name.c_str());
      continue;
    }
    objects.push_back({name, loadMesh(path, s->scale), s->up, true});
  }
  return objects;
}

}  // namespace kinect3d::cli
