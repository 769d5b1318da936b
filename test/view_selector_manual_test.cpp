// Checker of view_selector_manual.test: two views taken on the capture_view service, the end of the
// driver's recording completes the scan, and afterwards neither capture_view nor capture/finish
// takes or completes anything.
#include <filesystem>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include "kinect3d/CaptureView.h"
#include "kinect3d/RGBDView.h"

namespace {

struct Collected {
  std::mutex mutex;
  std::vector<uint32_t> view_ids;
  int complete = 0;
};

}  // namespace

TEST(ViewSelectorManual, ServiceTakesViewsAndEndOfRecordingCompletes) {
  ros::NodeHandle nh, pnh("~");
  std::string scan_dir;
  ASSERT_TRUE(pnh.getParam("scan", scan_dir));
  Collected c;
  ros::Subscriber views_sub = nh.subscribe<kinect3d::RGBDView>("views", 10, [&](const kinect3d::RGBDView::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(c.mutex);
    c.view_ids.push_back(m->view_id);
  });
  ros::Subscriber complete_sub =
      nh.subscribe<std_msgs::Empty>("scan/complete", 1, [&](const std_msgs::Empty::ConstPtr&) {
        std::lock_guard<std::mutex> lock(c.mutex);
        ++c.complete;
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(ros::service::waitForService("capture_view", ros::Duration(60.0)));

  // Until the driver streams, there is nothing to take: a clear refusal, not a hang.
  kinect3d::CaptureView capture;
  int taken = 0;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (taken < 2 && ros::WallTime::now() < deadline) {
    ASSERT_TRUE(ros::service::call("capture_view", capture));
    if (capture.response.success) {
      EXPECT_EQ(capture.response.view_id, static_cast<uint32_t>(taken));
      EXPECT_EQ(capture.response.message, "ok");
      ++taken;
    } else {
      EXPECT_FALSE(capture.response.message.empty());
    }
    ros::WallDuration(0.3).sleep();
  }
  ASSERT_EQ(taken, 2);

  // 15 frames at 3 Hz: the recording ends within seconds and the driver says so.
  const ros::WallTime end_deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::WallTime::now() < end_deadline) {
    {
      std::lock_guard<std::mutex> lock(c.mutex);
      if (c.complete) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(0.5).sleep();
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    EXPECT_EQ(c.complete, 1) << "scan/complete once, at the end of the recording";
    EXPECT_EQ(c.view_ids, (std::vector<uint32_t>{0, 1}));
  }
  ASSERT_TRUE(ros::service::call("capture_view", capture));
  EXPECT_FALSE(capture.response.success);
  EXPECT_NE(capture.response.message.find("already complete"), std::string::npos) << capture.response.message;
  std_srvs::Trigger finish;
  ASSERT_TRUE(ros::service::call("capture/finish", finish));
  EXPECT_FALSE(finish.response.success);
  ros::WallDuration(0.5).sleep();
  std::lock_guard<std::mutex> lock(c.mutex);
  EXPECT_EQ(c.complete, 1);
  EXPECT_EQ(c.view_ids.size(), 2u);
  std::filesystem::remove_all(scan_dir);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "view_selector_manual_test");
  return RUN_ALL_TESTS();
}
