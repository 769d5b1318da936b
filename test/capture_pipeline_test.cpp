// Checker of capture_pipeline.test: collects the views on `segmented` until `scan/complete` (plus a
// grace period for stragglers) and compares each mask with the simulator's ground truth.
#include <filesystem>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Empty.h>

#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/green_screen_segmenter.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/views_folder.h"
#include "ros/conversions.h"

namespace kinect3d {
namespace {

struct Collected {
  std::mutex mutex;
  std::vector<RGBDFrame> views;
  bool complete = false;
};

/// Index of the scan frame whose colour equals `rgb` exactly (rgb8 travels losslessly), or -1.
int findFrame(const ViewsFolder& scan, const cv::Mat& rgb) {
  for (size_t i = 0; i < scan.size(); ++i) {
    const RGBDFrame f = scan.read(i);
    if (f.rgb.size() == rgb.size() && cv::countNonZero(f.rgb.reshape(1) != rgb.reshape(1)) == 0) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

TEST(CapturePipeline, DeliversExactlyTheBudgetOfSegmentedViews) {
  ros::NodeHandle nh, pnh("~");
  std::string scan_dir;
  int views = 0, every_n = 0;
  ASSERT_TRUE(pnh.getParam("scan", scan_dir));
  ASSERT_TRUE(pnh.getParam("views", views));
  ASSERT_TRUE(pnh.getParam("every_n", every_n));

  Collected c;
  ros::Subscriber views_sub =
      nh.subscribe<kinect3d::RGBDView>("segmented", 50, [&](const kinect3d::RGBDView::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(c.mutex);
        c.views.push_back(ros_conversions::frameFromView(*m));
      });
  ros::Subscriber complete_sub =
      nh.subscribe<std_msgs::Empty>("scan/complete", 1, [&](const std_msgs::Empty::ConstPtr&) {
        std::lock_guard<std::mutex> lock(c.mutex);
        c.complete = true;
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(c.mutex);
      if (c.complete && static_cast<int>(c.views.size()) >= views) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(1.5).sleep();  // any extra view would arrive now
  spinner.stop();

  std::lock_guard<std::mutex> lock(c.mutex);
  EXPECT_TRUE(c.complete) << "no scan/complete within 90 s";
  ASSERT_EQ(static_cast<int>(c.views.size()), views);
  ASSERT_TRUE(std::filesystem::is_directory(scan_dir + "/gt_mask")) << "simulator wrote no gt_mask/ in " << scan_dir;
  const ViewsFolder scan(scan_dir);
  int previous = -1;
  for (size_t k = 0; k < c.views.size(); ++k) {
    const RGBDFrame& v = c.views[k];
    EXPECT_EQ(v.view_id, k);
    ASSERT_TRUE(v.hasMask()) << "view " << k << " was not segmented";
    const int index = findFrame(scan, v.rgb);
    ASSERT_GE(index, 0) << "view " << k << " matches no frame of the scan";
    EXPECT_GT(index, previous) << "views arrive in capture order";
    if (previous >= 0) EXPECT_GE(index - previous, every_n) << "every_n frames apart (more when frames dropped)";
    previous = index;
    const cv::Mat gt = readSingleChannelImage(scan_dir + "/gt_mask/" + scan.name(index) + ".png");
    const double iou = maskIoU(v.mask, gt);
    EXPECT_GE(iou, 0.95) << "view " << k << " (scan frame " << index << ")";
    // REP 118 outside the object.
    for (int y = 0; y < v.depth.rows; y += 3) {
      for (int x = 0; x < v.depth.cols; x += 3) {
        if (!v.mask.at<uint8_t>(y, x)) ASSERT_TRUE(std::isnan(v.depth.at<float>(y, x)));
      }
    }
  }
  std::filesystem::remove_all(scan_dir);
}

}  // namespace kinect3d

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "capture_pipeline_test");
  return RUN_ALL_TESTS();
}
