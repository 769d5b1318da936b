#pragma once
// The TUM RGB-D benchmark format as published: rgb.txt and depth.txt ("timestamp filename"),
// depth PNGs in 1/5000 m, optional groundtruth.txt (TUM trajectory) and, our addition, an
// optional camera.yaml overriding the intrinsics.
#include <string>
#include <vector>

#include "kinect3d_capture/frame_source.h"

namespace kinect3d {

class TumDataset : public FrameSource {
 public:
  /// Associates every depth image with the rgb image closest in time (at most max_difference s
  /// apart, as TUM's associate.py), and with ground truth by nearest timestamp within the same
  /// tolerance. Intrinsics: camera.yaml if present, else the freiburg1/2/3 calibration named by
  /// the folder, else the ROS default (525, 319.5, 239.5). Throws InputError on missing lists,
  /// malformed lines or no associated pairs.
  explicit TumDataset(const std::string& dir, double max_difference = 0.02);

  std::string kind() const override { return "TUM RGB-D folder"; }
  std::string path() const override { return dir_; }
  size_t size() const override { return pairs_.size(); }
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  RGBDFrame read(size_t i) const override;
  std::optional<Eigen::Isometry3d> groundTruth(size_t i) const override;

 private:
  struct Pair {
    double stamp;
    std::string rgb, depth;
    int gt = -1;
  };
  std::string dir_;
  CameraIntrinsics intrinsics_;
  std::vector<Pair> pairs_;
  std::vector<StampedPose> ground_truth_;
};

}  // namespace kinect3d
