#pragma once
// The model files of DESIGN.md section 4, written the same way by `kinect3d reconstruct` and the
// modeling node: model.ply (mesh with vertex colours), model.obj + model.mtl (vertex colours as
// "v x y z r g b"; no texture atlas), model.pcd (the smoothed cloud) and model_cloud.ply (the smoothed
// cloud), through PCL's writers except the OBJ (PCL's drops vertex colours).
#include <string>
#include <vector>

#include "kinect3d_modeling/model_builder.h"

namespace kinect3d {

/// The format names writeModel accepts: "ply", "obj", "pcd", "cloud_ply".
const std::vector<std::string>& modelFormats();

/// Writes `model` into `directory` (created if missing) in each of `formats`; returns the paths
/// written. Throws InputError naming the format or the file when a format is unknown or a file
/// cannot be written.
std::vector<std::string> writeModel(const BuiltModel& model, const std::string& directory,
                                    const std::vector<std::string>& formats);

}  // namespace kinect3d
