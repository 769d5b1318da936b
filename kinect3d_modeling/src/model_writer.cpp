#include "kinect3d_modeling/model_writer.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "kinect3d_capture/error.h"

namespace fs = std::filesystem;

namespace kinect3d {

namespace {

// PCL's saveOBJFile(PolygonMesh) drops the vertex colours, so the OBJ is written here: "v x y z r g b" (the
// vertex-colour extension MeshLab, Open3D and Blender read), "vn" normals, "f a//a b//b c//c" (1-based), and a
// one-material MTL beside it so viewers that need a material find a white diffuse one.
int writeColouredObj(const std::string& path, const pcl::PolygonMesh& mesh) {
  ViewCloud vertices;
  pcl::fromPCLPointCloud2(mesh.cloud, vertices);
  const fs::path obj(path);
  const std::string mtl_name = obj.stem().string() + ".mtl";
  {
    std::ofstream mtl(obj.parent_path() / mtl_name);
    if (!mtl) return -1;
    mtl << "# kinect3d model material: colours are per vertex in the OBJ\n"
           "newmtl model\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\n";
    if (!mtl) return -1;
  }
  std::ofstream out(path);
  if (!out) return -1;
  out << "# kinect3d model: " << vertices.size() << " vertices, " << mesh.polygons.size()
      << " triangles; vertex colours as v x y z r g b (0..1)\n";
  out << "mtllib " << mtl_name << "\nusemtl model\n";
  char line[160];
  for (const ViewPoint& p : vertices) {
    std::snprintf(line, sizeof line, "v %.6f %.6f %.6f %.4f %.4f %.4f\n", p.x, p.y, p.z, p.r / 255.0, p.g / 255.0,
                  p.b / 255.0);
    out << line;
  }
  for (const ViewPoint& p : vertices) {
    std::snprintf(line, sizeof line, "vn %.5f %.5f %.5f\n", p.normal_x, p.normal_y, p.normal_z);
    out << line;
  }
  for (const pcl::Vertices& f : mesh.polygons) {
    out << 'f';
    for (const auto i : f.vertices) out << ' ' << i + 1 << "//" << i + 1;
    out << '\n';
  }
  return out ? 0 : -1;
}

}  // namespace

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
      rc = writeColouredObj(path, model.mesh);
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
