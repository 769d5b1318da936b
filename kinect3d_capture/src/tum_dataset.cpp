#include "kinect3d_capture/tum_dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

struct Entry {
  double stamp;
  std::string file;
};

std::vector<Entry> readList(const fs::path& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path.string() + ": missing (a TUM RGB-D folder needs rgb.txt and depth.txt)");
  std::vector<Entry> entries;
  std::string line;
  int number = 0;
  while (std::getline(f, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream in(line);
    Entry e;
    if (!(in >> e.stamp >> e.file)) throw InputError(path.string() + ":" + std::to_string(number) + ": expected 'timestamp filename'");
    entries.push_back(e);
  }
  return entries;
}

// Published calibrations of the three Freiburg Kinects (TUM RGB-D benchmark web page).
CameraIntrinsics tumIntrinsics(const std::string& dir) {
  CameraIntrinsics k = CameraIntrinsics::kinect1();
  const std::string name = fs::path(dir).filename().string() + fs::absolute(dir).string();
  if (name.find("freiburg1") != std::string::npos) {
    k.fx = 517.3, k.fy = 516.5, k.cx = 318.6, k.cy = 255.3;
  } else if (name.find("freiburg2") != std::string::npos) {
    k.fx = 520.9, k.fy = 521.0, k.cx = 325.1, k.cy = 249.7;
  } else if (name.find("freiburg3") != std::string::npos) {
    k.fx = 535.4, k.fy = 539.2, k.cx = 320.1, k.cy = 247.6;
  }
  k.camera_name = "tum";
  return k;
}

}  // namespace

TumDataset::TumDataset(const std::string& dir, double max_difference) : dir_(dir) {
  const fs::path root(dir);
  const auto rgb = readList(root / "rgb.txt");
  const auto depth = readList(root / "depth.txt");
  if (depth.empty()) throw InputError((root / "depth.txt").string() + ": lists no images");
  const fs::path yaml = root / "camera.yaml";
  intrinsics_ = fs::exists(yaml) ? readCameraYaml(yaml.string()) : tumIntrinsics(dir);
  // Nearest rgb stamp for each depth stamp; both lists are sorted by time in the published data,
  // but a linear scan keeps this correct for unsorted lists too.
  for (const Entry& d : depth) {
    const Entry* best = nullptr;
    for (const Entry& r : rgb) {
      if (!best || std::abs(r.stamp - d.stamp) < std::abs(best->stamp - d.stamp)) best = &r;
    }
    if (best && std::abs(best->stamp - d.stamp) <= max_difference) pairs_.push_back({d.stamp, best->file, d.file});
  }
  if (pairs_.empty()) {
    throw InputError(dir + ": no rgb/depth pairs within " + std::to_string(max_difference) + " s of each other");
  }
  const fs::path gt = root / "groundtruth.txt";
  if (fs::exists(gt)) {
    ground_truth_ = readTumTrajectory(gt.string());
    for (Pair& p : pairs_) {
      double best = max_difference;
      for (size_t j = 0; j < ground_truth_.size(); ++j) {
        const double diff = std::abs(ground_truth_[j].stamp - p.stamp);
        if (diff <= best) best = diff, p.gt = static_cast<int>(j);
      }
    }
  }
}

RGBDFrame TumDataset::read(size_t i) const {
  if (i >= pairs_.size()) throw InputError(dir_ + ": frame index " + std::to_string(i) + " out of range");
  const fs::path root(dir_);
  const Pair& p = pairs_[i];
  RGBDFrame frame;
  const std::string depth_path = (root / p.depth).string();
  frame.depth = depthFromUint16(readDepth16(depth_path), 5000.0);
  const std::string rgb_path = (root / p.rgb).string();
  frame.rgb = readColorImage(rgb_path);
  if (frame.rgb.size() != frame.depth.size()) {
    throw InputError(rgb_path + ": colour size differs from its depth image " + depth_path);
  }
  frame.intrinsics = intrinsics_;
  if (frame.depth.cols != intrinsics_.width || frame.depth.rows != intrinsics_.height) {
    frame.intrinsics = intrinsics_.scaled(static_cast<double>(frame.depth.cols) / intrinsics_.width);
  }
  frame.stamp = p.stamp;
  frame.view_id = static_cast<uint32_t>(i);
  return frame;
}

std::optional<Eigen::Isometry3d> TumDataset::groundTruth(size_t i) const {
  if (i >= pairs_.size() || pairs_[i].gt < 0) return std::nullopt;
  return ground_truth_[pairs_[i].gt].pose;
}

}  // namespace kinect3d
