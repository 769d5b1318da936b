#include "kinect3d_modeling/model_writer.h"

#include <algorithm>
#include <filesystem>

#include <pcl/io/obj_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "kinect3d_capture/error.h"

namespace fs = std::filesystem;

namespace kinect3d {

const std::vector<std::string>& modelFormats() {
  static const std::vector<std::string> formats = {"ply", "obj", "pcd", "cloud_ply"};
  return formats;
}

std::vector<std::string> writeModel(const BuiltModel& model, const std::string& directory,
                                    const std::vector<std::string>& formats) {
  for (const std::string& f : formats) {
    if (std::find(modelFormats().begin(), modelFormats().end(), f) == modelFormats().end())
      throw InputError("model format '" + f + "' is not one of ply, obj, pcd, cloud_ply");
  }
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw InputError(directory + ": cannot create the output folder (" + ec.message() + ")");
  std::vector<std::string> written;
  for (const std::string& f : formats) {
    const std::string path = (fs::path(directory) / (f == "cloud_ply" ? "model_cloud.ply" : "model." + f)).string();
    int rc = -1;
    if (f == "ply") {
      rc = pcl::io::savePLYFileBinary(path, model.mesh);
    } else if (f == "obj") {
      rc = pcl::io::saveOBJFile(path, model.mesh);
    } else if (f == "pcd") {
      rc = model.smoothed ? pcl::io::savePCDFileBinary(path, *model.smoothed) : -1;
    } else {
      rc = model.smoothed ? pcl::io::savePLYFileBinary(path, *model.smoothed) : -1;
    }
    if (rc != 0) throw InputError(path + ": cannot write the model (" + f + ")");
    written.push_back(fs::absolute(path).string());
  }
  return written;
}

}  // namespace kinect3d
