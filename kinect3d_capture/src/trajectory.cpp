#include "kinect3d_capture/trajectory.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include "kinect3d_capture/error.h"

namespace kinect3d {

std::vector<StampedPose> readTumTrajectory(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": trajectory file not found");
  std::vector<StampedPose> poses;
  std::string line;
  int number = 0;
  while (std::getline(f, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream in(line);
    double t, tx, ty, tz, qx, qy, qz, qw;
    if (!(in >> t >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) {
      throw InputError(path + ":" + std::to_string(number) + ": expected 't tx ty tz qx qy qz qw'");
    }
    Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw InputError(path + ":" + std::to_string(number) + ": quaternion is not unit length");
    }
    StampedPose p;
    p.stamp = t;
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.linear() = q.normalized().toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(tx, ty, tz);
    poses.push_back(p);
  }
  return poses;
}

void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses, const std::string& comment) {
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write trajectory");
  if (!comment.empty()) f << "# " << comment << "\n";
  f << "# timestamp tx ty tz qx qy qz qw\n" << std::setprecision(17);
  for (const auto& p : poses) {
    const Eigen::Quaterniond q(p.pose.rotation());
    const Eigen::Vector3d t = p.pose.translation();
    f << p.stamp << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
      << ' ' << q.w() << '\n';
  }
}

}  // namespace kinect3d
