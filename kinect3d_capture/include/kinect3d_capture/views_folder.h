#pragma once
// The views folder of DESIGN.md section 4: camera.yaml, rgb/NNNNNN.png, depth/NNNNNN.png (16-bit mm,
// 0 invalid), optional mask/NNNNNN.png, optional poses.txt (TUM) and reference.ply.
#include <string>
#include <vector>

#include "kinect3d_capture/frame_source.h"

namespace kinect3d {

class ViewsFolder : public FrameSource {
 public:
  /// Scans the folder; throws InputError on a missing camera.yaml, an empty depth/ folder,
  /// rgb/ and depth/ listing different views, or a poses.txt with a different count.
  explicit ViewsFolder(const std::string& dir);

  std::string kind() const override { return "views folder"; }
  std::string path() const override { return dir_; }
  size_t size() const override { return names_.size(); }
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  /// Throws InputError naming the PNG when it is unreadable, not 16-bit (depth), not 8-bit
  /// (rgb, mask) or not the size given by camera.yaml.
  RGBDFrame read(size_t i) const override;
  std::optional<Eigen::Isometry3d> groundTruth(size_t i) const override;

  bool hasPoses() const { return !poses_.empty(); }
  const std::vector<StampedPose>& poses() const { return poses_; }
  /// Path of reference.ply, or "" when there is none.
  std::string referencePath() const;
  /// File stem (e.g. "000007") of view i.
  const std::string& name(size_t i) const { return names_[i]; }

 private:
  std::string dir_;
  CameraIntrinsics intrinsics_;
  std::vector<std::string> names_;
  std::vector<StampedPose> poses_;
  bool has_rgb_ = false;
};

/// Writes a views folder: create() makes the folder and camera.yaml; write() adds one frame as
/// NNNNNN.png (view_id) in rgb/, depth/ and, when present, mask/.
class ViewsFolderWriter {
 public:
  ViewsFolderWriter(const std::string& dir, const CameraIntrinsics& intrinsics);
  void write(const RGBDFrame& frame);
  void writePoses(const std::vector<StampedPose>& poses);
  const std::string& dir() const { return dir_; }
  size_t written() const { return written_; }

 private:
  std::string dir_;
  size_t written_ = 0;
};

}  // namespace kinect3d
