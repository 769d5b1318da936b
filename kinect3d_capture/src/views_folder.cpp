#include "kinect3d_capture/views_folder.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/tum_dataset.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

std::vector<std::string> pngStems(const fs::path& dir) {
  std::vector<std::string> stems;
  if (!fs::is_directory(dir)) return stems;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") stems.push_back(entry.path().stem().string());
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

std::string viewName(uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06u", id);
  return buf;
}

void checkSize(const cv::Mat& image, const CameraIntrinsics& k, const std::string& path) {
  if (image.cols != k.width || image.rows != k.height) {
    throw InputError(path + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " but camera.yaml says " + std::to_string(k.width) + "x" + std::to_string(k.height));
  }
}

}  // namespace

ViewsFolder::ViewsFolder(const std::string& dir) : dir_(dir) {
  const fs::path root(dir);
  if (!fs::is_directory(root)) throw InputError(dir + ": not a directory");
  const fs::path yaml = root / "camera.yaml";
  if (!fs::exists(yaml)) throw InputError(dir + ": missing camera.yaml (a views folder needs the camera_info YAML)");
  intrinsics_ = readCameraYaml(yaml.string());
  names_ = pngStems(root / "depth");
  if (names_.empty()) throw InputError(dir + ": empty views folder (no depth/*.png)");
  const auto rgb = pngStems(root / "rgb");
  has_rgb_ = !rgb.empty();
  if (has_rgb_ && rgb != names_) {
    throw InputError(dir + ": rgb/ holds " + std::to_string(rgb.size()) + " images and depth/ " +
                     std::to_string(names_.size()) + ", or their names differ; every view needs both");
  }
  const fs::path poses = root / "poses.txt";
  if (fs::exists(poses)) {
    poses_ = readTumTrajectory(poses.string());
    if (poses_.size() != names_.size()) {
      throw InputError(poses.string() + ": holds " + std::to_string(poses_.size()) + " poses for " +
                       std::to_string(names_.size()) + " views");
    }
  }
}

RGBDFrame ViewsFolder::read(size_t i) const {
  if (i >= names_.size()) throw InputError(dir_ + ": view index " + std::to_string(i) + " out of range");
  const fs::path root(dir_);
  RGBDFrame frame;
  const std::string depth_path = (root / "depth" / (names_[i] + ".png")).string();
  const cv::Mat depth = readDepth16(depth_path);
  checkSize(depth, intrinsics_, depth_path);
  frame.depth = depthFromUint16(depth, 1000.0);
  if (has_rgb_) {
    const std::string rgb_path = (root / "rgb" / (names_[i] + ".png")).string();
    frame.rgb = readColorImage(rgb_path);
    checkSize(frame.rgb, intrinsics_, rgb_path);
  }
  const fs::path mask_path = root / "mask" / (names_[i] + ".png");
  if (fs::exists(mask_path)) {
    cv::Mat mask = readSingleChannelImage(mask_path.string());
    if (mask.depth() != CV_8U) throw InputError(mask_path.string() + ": mask must be 8-bit");
    checkSize(mask, intrinsics_, mask_path.string());
    frame.mask = mask > 0;
  }
  frame.intrinsics = intrinsics_;
  try {
    frame.view_id = static_cast<uint32_t>(std::stoul(names_[i]));
  } catch (const std::exception&) {
    frame.view_id = static_cast<uint32_t>(i);
  }
  frame.stamp = poses_.empty() ? static_cast<double>(i) : poses_[i].stamp;
  return frame;
}

std::optional<Eigen::Isometry3d> ViewsFolder::groundTruth(size_t i) const {
  if (i >= poses_.size()) return std::nullopt;
  return poses_[i].pose;
}

std::string ViewsFolder::referencePath() const {
  const fs::path p = fs::path(dir_) / "reference.ply";
  return fs::exists(p) ? p.string() : "";
}

ViewsFolderWriter::ViewsFolderWriter(const std::string& dir, const CameraIntrinsics& intrinsics) : dir_(dir) {
  std::error_code ec;
  for (const char* sub : {"rgb", "depth"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw InputError(dir + ": cannot create folder (" + ec.message() + ")");
  }
  writeCameraYaml((fs::path(dir) / "camera.yaml").string(), intrinsics);
}

void ViewsFolderWriter::write(const RGBDFrame& frame) {
  frame.validate(dir_ + " view " + std::to_string(frame.view_id));
  const std::string name = viewName(frame.view_id) + ".png";
  const fs::path root(dir_);
  writeImage((root / "depth" / name).string(), depthToUint16(frame.depth, 1000.0));
  if (frame.hasColor()) writeColorImage((root / "rgb" / name).string(), frame.rgb);
  if (frame.hasMask()) {
    fs::create_directories(root / "mask");
    writeImage((root / "mask" / name).string(), frame.mask);
  }
  ++written_;
}

void ViewsFolderWriter::writePoses(const std::vector<StampedPose>& poses) {
  writeTumTrajectory((fs::path(dir_) / "poses.txt").string(), poses, "view poses in the object frame (view -> object)");
}

std::unique_ptr<FrameSource> openFrameFolder(const std::string& path) {
  const fs::path root(path);
  if (!fs::exists(root)) throw InputError(path + ": no such file or directory");
  if (!fs::is_directory(root)) throw InputError(path + ": not a folder (expected a views folder or a TUM RGB-D folder)");
  if (fs::exists(root / "rgb.txt") || fs::exists(root / "depth.txt")) return std::make_unique<TumDataset>(path);
  if (fs::exists(root / "camera.yaml") || fs::is_directory(root / "depth")) return std::make_unique<ViewsFolder>(path);
  throw InputError(path + ": neither a views folder (camera.yaml, depth/) nor a TUM RGB-D folder (rgb.txt, depth.txt)");
}

}  // namespace kinect3d
