#include "kinect3d_capture/views_folder.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "kinect3d_capture/camera_yaml.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

RGBDFrame makeFrame(uint32_t id) {
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1().scaled(0.1);  // 64x48
  f.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.8f + 0.001f * id));
  f.depth.at<float>(3, 5) = NAN;
  f.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(200, 100, 50));
  f.mask = cv::Mat::zeros(48, 64, CV_8UC1);
  f.mask(cv::Rect(10, 10, 20, 20)).setTo(255);
  f.view_id = id;
  return f;
}

std::string expectInputError(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return "";
}

}  // namespace

TEST(ViewsFolder, WriteThenReadRoundTrips) {
  const std::string dir = kinect3d_test::scratchDir("views_roundtrip");
  ViewsFolderWriter writer(dir, makeFrame(0).intrinsics);
  std::vector<StampedPose> poses;
  for (uint32_t i = 0; i < 3; ++i) {
    writer.write(makeFrame(i));
    StampedPose p;
    p.stamp = i;
    p.pose.translation() = Eigen::Vector3d(0.1 * i, 0, 0);
    poses.push_back(p);
  }
  writer.writePoses(poses);
  ViewsFolder views(dir);
  ASSERT_EQ(views.size(), 3u);
  EXPECT_TRUE(views.hasPoses());
  const RGBDFrame f = views.read(2);
  EXPECT_EQ(f.view_id, 2u);
  EXPECT_NEAR(f.depth.at<float>(0, 0), 0.802f, 1e-6);
  EXPECT_TRUE(std::isnan(f.depth.at<float>(3, 5)));
  EXPECT_EQ(f.rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(200, 100, 50));  // RGB order survives the BGR file
  EXPECT_EQ(cv::countNonZero(f.mask), 400);
  EXPECT_NEAR(views.groundTruth(2)->translation().x(), 0.2, 1e-12);
  EXPECT_NEAR(f.intrinsics.fx, 52.5, 1e-9);
}

TEST(ViewsFolder, MissingCameraYamlIsNamed) {
  const std::string dir = kinect3d_test::scratchDir("views_no_yaml");
  fs::create_directories(dir + "/depth");
  const std::string msg = expectInputError([&] { ViewsFolder v(dir); });
  EXPECT_NE(msg.find("camera.yaml"), std::string::npos) << msg;
}

TEST(ViewsFolder, EmptyFolderIsRejected) {
  const std::string dir = kinect3d_test::scratchDir("views_empty");
  writeCameraYaml(dir + "/camera.yaml", CameraIntrinsics::kinect1());
  const std::string msg = expectInputError([&] { ViewsFolder v(dir); });
  EXPECT_NE(msg.find("empty views folder"), std::string::npos) << msg;
}

TEST(ViewsFolder, SizeMismatchEightBitDepthAndCorruptPngAreNamed) {
  const std::string dir = kinect3d_test::scratchDir("views_bad");
  ViewsFolderWriter writer(dir, makeFrame(0).intrinsics);
  writer.write(makeFrame(0));
  writer.write(makeFrame(1));
  writer.write(makeFrame(2));
  cv::imwrite(dir + "/depth/000000.png", cv::Mat(10, 10, CV_16UC1, cv::Scalar(800)));
  cv::imwrite(dir + "/depth/000001.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(80)));
  std::ofstream(dir + "/depth/000002.png") << "not a png";
  ViewsFolder views(dir);
  std::string msg = expectInputError([&] { views.read(0); });
  EXPECT_NE(msg.find("000000.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("10x10"), std::string::npos) << msg;
  msg = expectInputError([&] { views.read(1); });
  EXPECT_NE(msg.find("16-bit"), std::string::npos) << msg;
  msg = expectInputError([&] { views.read(2); });
  EXPECT_NE(msg.find("unreadable"), std::string::npos) << msg;
}

TEST(ViewsFolder, MissingRgbForADepthViewIsRejected) {
  const std::string dir = kinect3d_test::scratchDir("views_rgb_missing");
  ViewsFolderWriter writer(dir, makeFrame(0).intrinsics);
  writer.write(makeFrame(0));
  writer.write(makeFrame(1));
  fs::remove(dir + "/rgb/000001.png");
  const std::string msg = expectInputError([&] { ViewsFolder v(dir); });
  EXPECT_NE(msg.find("rgb/"), std::string::npos) << msg;
}

TEST(CameraYaml, RoundTripAndMalformedFile) {
  const std::string dir = kinect3d_test::scratchDir("camera_yaml");
  CameraIntrinsics k = CameraIntrinsics::kinect1();
  k.fx = 517.3;
  k.cy = 255.3;
  writeCameraYaml(dir + "/c.yaml", k);
  const CameraIntrinsics r = readCameraYaml(dir + "/c.yaml");
  EXPECT_EQ(r.width, 640);
  EXPECT_DOUBLE_EQ(r.fx, 517.3);
  EXPECT_DOUBLE_EQ(r.cy, 255.3);
  std::ofstream(dir + "/bad.yaml") << "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [1, 2]}\n";
  const std::string msg = expectInputError([&] { readCameraYaml(dir + "/bad.yaml"); });
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
}

}  // namespace kinect3d
