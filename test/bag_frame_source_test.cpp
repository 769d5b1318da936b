// The rosbag reader of the ROS layer (no master needed): driver-topic bags in 16UC1 mm and
// TUM-style bags in 32FC1 metres, plus corrupt and incomplete bags.
#include "ros/bag_frame_source.h"

#include <fstream>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <ros/time.h>
#include <rosbag/bag.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"
#include "ros/conversions.h"

namespace kinect3d {
namespace {

std_msgs::Header header(double t, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = ros::Time(t);
  h.frame_id = frame;
  return h;
}

void writeBag(const std::string& path, const std::string& depth_topic, const std::string& rgb_topic,
              const std::string& encoding, bool with_info) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const CameraIntrinsics k = CameraIntrinsics::kinect1().scaled(0.1);
  for (int i = 0; i < 3; ++i) {
    const double t = 10.0 + i;
    cv::Mat depth_m(k.height, k.width, CV_32FC1, cv::Scalar(0.5 + 0.1 * i));
    depth_m.at<float>(0, 0) = NAN;
    cv::Mat rgb(k.height, k.width, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    const auto h = header(t, "camera_rgb_optical_frame");
    bag.write(rgb_topic, h.stamp, ros_conversions::imageFromColor(rgb, h));
    bag.write(depth_topic, h.stamp + ros::Duration(0.005),
              ros_conversions::imageFromDepth(depth_m, header(t + 0.005, h.frame_id), encoding));
    if (with_info) {
      const std::string ns = depth_topic.substr(0, depth_topic.rfind('/'));
      bag.write(ns + "/camera_info", h.stamp, ros_conversions::toCameraInfo(k, h));
    }
  }
}

}  // namespace

TEST(BagFrameSource, ReadsDriverTopicsInMillimetres) {
  ros::Time::init();
  const std::string path = kinect3d_test::scratchDir("bag_mm") + "/scan.bag";
  writeBag(path, "/camera/depth_registered/image_raw", "/camera/rgb/image_raw", "16UC1", true);
  BagFrameSource source(path);
  ASSERT_EQ(source.size(), 3u);
  EXPECT_EQ(source.depthTopic(), "/camera/depth_registered/image_raw");
  const RGBDFrame f = source.read(2);
  EXPECT_NEAR(f.depth.at<float>(5, 5), 0.7f, 1e-6);
  EXPECT_TRUE(std::isnan(f.depth.at<float>(0, 0)));
  EXPECT_EQ(f.rgb.at<cv::Vec3b>(1, 1), cv::Vec3b(20, 20, 30));
  EXPECT_EQ(f.intrinsics.width, 64);
}

TEST(BagFrameSource, ReadsTumStyleMetricDepth) {
  ros::Time::init();
  const std::string path = kinect3d_test::scratchDir("bag_tum") + "/tum.bag";
  writeBag(path, "/camera/depth/image", "/camera/rgb/image_color", "32FC1", true);
  BagFrameSource source(path);
  ASSERT_EQ(source.size(), 3u);
  EXPECT_NEAR(source.read(1).depth.at<float>(3, 3), 0.6f, 1e-6);
}

TEST(BagFrameSource, ReadsOpenni2RectifiedMetricDepth) {
  ros::Time::init();
  const std::string path = kinect3d_test::scratchDir("bag_rect") + "/rect.bag";
  writeBag(path, "/camera/depth_registered/hw_registered/image_rect", "/camera/rgb/image_rect_color", "32FC1", true);
  BagFrameSource source(path);
  ASSERT_EQ(source.size(), 3u);
  EXPECT_EQ(source.depthTopic(), "/camera/depth_registered/hw_registered/image_rect");
  EXPECT_EQ(source.rgbTopic(), "/camera/rgb/image_rect_color");
  EXPECT_NEAR(source.read(0).depth.at<float>(3, 3), 0.5f, 1e-6);
}

TEST(BagFrameSource, ReadsMono16DepthAsMillimetres) {
  ros::Time::init();
  const std::string path = kinect3d_test::scratchDir("bag_mono16") + "/mono16.bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    const CameraIntrinsics k = CameraIntrinsics::kinect1().scaled(0.1);
    const auto h = header(10.0, "camera_rgb_optical_frame");
    sensor_msgs::ImagePtr depth =
        ros_conversions::imageFromDepth(cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0.812)), h, "16UC1");
    depth->encoding = "mono16";
    bag.write("/camera/rgb/image_raw", h.stamp,
              ros_conversions::imageFromColor(cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(1, 2, 3)), h));
    bag.write("/camera/depth_registered/image_raw", h.stamp, depth);
    bag.write("/camera/depth_registered/camera_info", h.stamp, ros_conversions::toCameraInfo(k, h));
  }
  BagFrameSource source(path);
  ASSERT_EQ(source.size(), 1u);
  EXPECT_NEAR(source.read(0).depth.at<float>(2, 2), 0.812f, 1e-6);
}

TEST(BagFrameSource, CorruptBagAndMissingCameraInfoAreNamed) {
  ros::Time::init();
  const std::string dir = kinect3d_test::scratchDir("bag_bad");
  std::ofstream(dir + "/corrupt.bag") << "#ROSBAG V2.0\nthis is not a bag";
  try {
    BagFrameSource source(dir + "/corrupt.bag");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.bag"), std::string::npos) << e.what();
  }
  writeBag(dir + "/noinfo.bag", "/camera/depth_registered/image_raw", "/camera/rgb/image_raw", "16UC1", false);
  try {
    BagFrameSource source(dir + "/noinfo.bag");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_info"), std::string::npos) << e.what();
  }
}

}  // namespace kinect3d
