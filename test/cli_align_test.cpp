// `kinect3d simulate | segment | register | align` and `kinect3d reconstruct` as a batch user runs them:
// global alignment must bring the drifting pairwise poses of a full turn closer to the ground truth.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "kinect3d_capture/trajectory.h"
#include "kinect3d_test/run_cli.h"
#include "kinect3d_test/shared_data.h"

namespace {

/// Rotation errors (deg) of `estimate` against `truth` (both view -> object, matched by stamp).
std::vector<double> rotationErrors(const std::string& estimate, const std::string& truth) {
  const auto est = kinect3d::readTumTrajectory(estimate);
  const auto gt = kinect3d::readTumTrajectory(truth);
  std::vector<double> errors;
  for (const auto& e : est) {
    for (const auto& g : gt) {
      if (std::abs(e.stamp - g.stamp) > 1e-6) continue;
      const Eigen::Matrix3d d = g.pose.rotation().transpose() * e.pose.rotation();
      errors.push_back(Eigen::AngleAxisd(d).angle() * 180.0 / M_PI);
    }
  }
  return errors;
}

double worst(const std::vector<double>& v) { return v.empty() ? 1e9 : *std::max_element(v.begin(), v.end()); }

}  // namespace

TEST(CliAlign, GlobalAlignmentReducesTheDriftOfARegisteredTurn) {
  const std::string dir = kinect3d_test::scratchDir("cli_align");
  ASSERT_EQ(kinect3d_test::runCli("simulate --object cylinder --views 15 --out " + dir + "/scan").status, 0);
  ASSERT_EQ(kinect3d_test::runCli("segment " + dir + "/scan --out " + dir + "/seg").status, 0);
  const auto reg = kinect3d_test::runCli("register " + dir + "/seg --out " + dir + "/pairwise.txt");
  ASSERT_EQ(reg.status, 0) << reg.output;
  const auto before = rotationErrors(dir + "/pairwise.txt", dir + "/scan/poses.txt");
  // The default pose graph (turntable motion) and the thesis' SLERP step both close the loop 0 <-> 14.
  for (const std::string method : {"posegraph", "elch"}) {
    const auto align = kinect3d_test::runCli("align " + dir + "/seg --poses " + dir + "/pairwise.txt --out " + dir +
                                             "/aligned_" + method + ".txt --global " + method);
    ASSERT_EQ(align.status, 0) << align.output;
    EXPECT_NE(align.output.find("loop 0 <-> 14"), std::string::npos) << align.output;
    if (method == "posegraph")
      EXPECT_NE(align.output.find("motion: auto -> turntable"), std::string::npos) << align.output;
    const auto after = rotationErrors(dir + "/aligned_" + method + ".txt", dir + "/scan/poses.txt");
    ASSERT_GE(after.size(), before.size()) << method;
    ASSERT_GE(after.size(), 12u);
    EXPECT_LT(after.back(), 0.5 * before.back()) << method << ": last view before " << before.back() << " deg";
    EXPECT_LT(worst(after), worst(before)) << method << ": worst view before " << worst(before) << " deg";
    EXPECT_LT(worst(after), method == "posegraph" ? 0.5 : 1.0) << method;
  }
}

TEST(CliAlign, BadGlobalAlignmentOptionsAreNamed) {
  const std::string dir = kinect3d_test::scratchDir("cli_align_options");
  ASSERT_EQ(kinect3d_test::runCli("simulate --object box --views 4 --out " + dir + "/scan").status, 0);
  const std::string base = "align " + dir + "/scan --poses " + dir + "/scan/poses.txt --out " + dir + "/a.txt ";
  auto r = kinect3d_test::runCli(base + "--global bundle");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("'bundle' is not one of none, elch, posegraph"), std::string::npos) << r.output;
  r = kinect3d_test::runCli(base + "--motion wobbly");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("'wobbly' is not one of auto, turntable, free"), std::string::npos) << r.output;
  r = kinect3d_test::runCli(base + "--motion free --turntable-step-deg 24");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("needs --motion turntable"), std::string::npos) << r.output;
}

TEST(CliAlign, PosesThatMatchNoViewAreAClearError) {
  const std::string dir = kinect3d_test::scratchDir("cli_align_bad");
  ASSERT_EQ(kinect3d_test::runCli("simulate --object box --views 4 --out " + dir + "/scan").status, 0);
  { std::ofstream(dir + "/other.txt") << "123.0 0 0 0 0 0 0 1\n"; }
  const auto r = kinect3d_test::runCli("align " + dir + "/scan --poses " + dir + "/other.txt --out " + dir + "/a.txt");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no pose matches a view"), std::string::npos) << r.output;
}
