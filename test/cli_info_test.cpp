// `kinect3d info` on each input format, run as the user runs it (the built executable).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <opencv2/imgcodecs.hpp>

#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/run_cli.h"
#include "kinect3d_test/shared_data.h"
#include "ros/conversions.h"

namespace kinect3d {
namespace {

RGBDFrame frame(uint32_t id, const CameraIntrinsics& k) {
  RGBDFrame f;
  f.intrinsics = k;
  f.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0.75f));
  f.depth(cv::Rect(0, 0, k.width / 2, k.height)).setTo(NAN);  // 50 % holes
  f.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(1, 2, 3));
  f.view_id = id;
  return f;
}

}  // namespace

TEST(CliInfo, ViewsFolderReportsViewsSizeIntrinsicsRangeAndHoles) {
  const std::string dir = kinect3d_test::scratchDir("cli_info_views");
  const CameraIntrinsics k = CameraIntrinsics::kinect1().scaled(0.25);
  ViewsFolderWriter w(dir, k);
  for (uint32_t i = 0; i < 3; ++i) w.write(frame(i, k));
  const kinect3d_test::CliResult r = kinect3d_test::runCli("info " + dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("views folder"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("views:       3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("160x120"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fx 131.25"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.750 - 0.750 m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("hole fraction: 50.0 %"), std::string::npos) << r.output;
}

TEST(CliInfo, TumFolderAndBagAreRecognised) {
  ros::Time::init();
  const std::string dir = kinect3d_test::scratchDir("cli_info_tum");
  std::filesystem::create_directories(dir + "/rgb");
  std::filesystem::create_directories(dir + "/depth");
  const CameraIntrinsics k = CameraIntrinsics::kinect1().scaled(0.25);
  const RGBDFrame f = frame(0, k);
  cv::imwrite(dir + "/rgb/1.png", f.rgb);
  cv::imwrite(dir + "/depth/1.png", depthToUint16(f.depth, 5000.0));
  std::ofstream(dir + "/rgb.txt") << "1.0 rgb/1.png\n";
  std::ofstream(dir + "/depth.txt") << "1.0 depth/1.png\n";
  kinect3d_test::CliResult r = kinect3d_test::runCli("info " + dir);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("TUM RGB-D folder"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0.750 - 0.750 m"), std::string::npos) << r.output;

  const std::string bag_path = dir + "/scan.bag";
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    std_msgs::Header h;
    h.stamp = ros::Time(5.0);
    h.frame_id = "camera_rgb_optical_frame";
    bag.write("/camera/rgb/image_raw", h.stamp, ros_conversions::imageFromColor(f.rgb, h));
    bag.write("/camera/depth_registered/image_raw", h.stamp, ros_conversions::imageFromDepth(f.depth, h, "16UC1"));
    bag.write("/camera/depth_registered/camera_info", h.stamp, ros_conversions::toCameraInfo(k, h));
  }
  r = kinect3d_test::runCli("info " + bag_path);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rosbag"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/camera/depth_registered/image_raw"), std::string::npos) << r.output;
}

TEST(CliInfo, BadPathFailsWithANamedError) {
  const kinect3d_test::CliResult r = kinect3d_test::runCli("info /nonexistent/kinect3d");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("/nonexistent/kinect3d"), std::string::npos) << r.output;
  const kinect3d_test::CliResult unknown = kinect3d_test::runCli("frobnicate");
  EXPECT_EQ(unknown.status, 2);
}

}  // namespace kinect3d
