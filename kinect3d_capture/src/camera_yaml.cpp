#include "kinect3d_capture/camera_yaml.h"

#include <fstream>
#include <iomanip>

#include <yaml-cpp/yaml.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {

CameraIntrinsics readCameraYaml(const std::string& path) {
  if (!std::ifstream(path).good()) throw InputError(path + ": camera calibration file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not valid YAML (" + std::string(e.what()) + ")");
  }
  CameraIntrinsics k;
  try {
    if (!root["image_width"] || !root["image_height"]) throw InputError(path + ": missing image_width/image_height");
    k.width = root["image_width"].as<int>();
    k.height = root["image_height"].as<int>();
    if (root["camera_name"]) k.camera_name = root["camera_name"].as<std::string>();
    const YAML::Node km = root["camera_matrix"]["data"];
    if (!km || km.size() != 9) throw InputError(path + ": camera_matrix.data must hold 9 numbers");
    k.fx = km[0].as<double>();
    k.cx = km[2].as<double>();
    k.fy = km[4].as<double>();
    k.cy = km[5].as<double>();
    if (root["distortion_model"]) k.distortion_model = root["distortion_model"].as<std::string>();
    if (root["distortion_coefficients"] && root["distortion_coefficients"]["data"]) {
      k.distortion = root["distortion_coefficients"]["data"].as<std::vector<double>>();
    }
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed camera_info YAML (" + std::string(e.what()) + ")");
  }
  if (!k.valid()) throw InputError(path + ": invalid intrinsics (image size and fx, fy must be > 0)");
  return k;
}

void writeCameraYaml(const std::string& path, const CameraIntrinsics& k) {
  YAML::Emitter out;
  out << YAML::DoublePrecision(12);
  auto matrix = [&out](const char* name, int rows, int cols, const std::vector<double>& data) {
    out << YAML::Key << name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
    out << YAML::Key << "data" << YAML::Value << YAML::Flow << data << YAML::EndMap;
  };
  std::vector<double> d = k.distortion;
  if (d.empty()) d.assign(5, 0.0);
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << k.width;
  out << YAML::Key << "image_height" << YAML::Value << k.height;
  out << YAML::Key << "camera_name" << YAML::Value << k.camera_name;
  matrix("camera_matrix", 3, 3, {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1});
  out << YAML::Key << "distortion_model" << YAML::Value << k.distortion_model;
  matrix("distortion_coefficients", 1, static_cast<int>(d.size()), d);
  matrix("rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  matrix("projection_matrix", 3, 4, {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0});
  out << YAML::EndMap;
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write camera calibration");
  f << out.c_str() << "\n";
}

}  // namespace kinect3d
