// Checker of the bag_variant_*.test rostests: a simulated scan's bag rewritten as another driver's or
// dataset's bag (test/scripts/bag_variant.py), or with faults in the middle, is played into view_selector
// through the remaps of launch/includes/pipeline.launch.xml. Exactly the frames expected good become
// views, in order, each carrying the simulator's colour and depth (so an encoding read wrongly, bgr8 as
// rgb8 or millimetres as metres, shows); every fault is named by a view_selector warning giving the topic
// and the frame's stamp, and a clean bag gives no warning. With `expect_model`, the modeling node writes
// a model from the views.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Empty.h>

#include "kinect3d/ModelStatus.h"
#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/views_folder.h"
#include "ros/conversions.h"

namespace {

std::mutex mutex;
std::vector<kinect3d::RGBDView::ConstPtr> views;
std::vector<std::string> warnings;  // view_selector's, WARN and above
bool complete = false;
kinect3d::ModelStatus::ConstPtr model_status;

void onView(const kinect3d::RGBDView::ConstPtr& v) {
  std::lock_guard<std::mutex> lock(mutex);
  views.push_back(v);
}
void onLog(const rosgraph_msgs::Log::ConstPtr& log) {
  std::lock_guard<std::mutex> lock(mutex);
  // As a node the warning comes from /view_selector; as a nodelet from the manager's process, and only the
  // stage's own prefix says which nodelet wrote it.
  const bool from_view_selector = log->name == "/view_selector" || log->msg.rfind("view_selector: ", 0) == 0;
  if (from_view_selector && log->level >= rosgraph_msgs::Log::WARN) warnings.push_back(log->msg);
}
void onComplete(const std_msgs::Empty::ConstPtr&) {
  std::lock_guard<std::mutex> lock(mutex);
  complete = true;
}
void onStatus(const kinect3d::ModelStatus::ConstPtr& s) {
  std::lock_guard<std::mutex> lock(mutex);
  model_status = s;
}

/// The stamps of the colour frames of the original bag, in order.
std::vector<ros::Time> frameStamps(const std::string& bag_path) {
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  std::vector<ros::Time> stamps;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(std::string("/camera/rgb/image_raw")))) {
    stamps.push_back(m.instantiate<sensor_msgs::Image>()->header.stamp);
  }
  return stamps;
}

std::string stampText(const ros::Time& t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.3f", t.toSec());
  return buf;
}

}  // namespace

TEST(BagVariant, TheGoodFramesBecomeViewsAndEveryFaultIsNamed) {
  ros::NodeHandle nh, pnh("~");
  std::string scan, bag;
  std::vector<int> good;
  std::vector<std::string> expected_warnings;
  bool expect_model = false;
  ASSERT_TRUE(pnh.getParam("scan", scan));
  ASSERT_TRUE(pnh.getParam("bag", bag));
  ASSERT_TRUE(pnh.getParam("good_frames", good));
  pnh.getParam("warnings", expected_warnings);
  pnh.getParam("expect_model", expect_model);
  ros::Subscriber view_sub = nh.subscribe("views", 100, onView);
  ros::Subscriber log_sub = nh.subscribe("/rosout", 500, onLog);
  ros::Subscriber complete_sub = nh.subscribe("scan/complete", 1, onComplete);
  ros::Subscriber status_sub = nh.subscribe("model/status", 10, onStatus);

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(expect_model ? 200.0 : 60.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const bool model_done =
          !expect_model || (model_status && (model_status->stage == "done" || model_status->stage == "failed"));
      if (complete && model_done) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(1.5).sleep();  // late views or warnings would arrive now
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_TRUE(complete) << "scan/complete was not published";

  const std::vector<ros::Time> stamps = frameStamps(bag);
  kinect3d::ViewsFolder truth(scan);
  ASSERT_EQ(stamps.size(), truth.size());
  ASSERT_EQ(views.size(), good.size()) << "views taken";
  for (size_t k = 0; k < views.size(); ++k) {
    const auto& v = *views[k];
    ASSERT_LT(static_cast<size_t>(good[k]), stamps.size());
    EXPECT_EQ(v.view_id, k);
    EXPECT_EQ(v.header.stamp, stamps[good[k]]) << "view " << k << " should be frame " << good[k];
    const kinect3d::RGBDFrame got = kinect3d::ros_conversions::frameFromView(v);
    const kinect3d::RGBDFrame want = truth.read(good[k]);
    ASSERT_EQ(got.depth.size(), want.depth.size());
    ASSERT_EQ(got.rgb.size(), want.rgb.size());
    // Colour: bit-exact through every encoding (bgr8 swapped back).
    EXPECT_EQ(cv::norm(got.rgb, want.rgb, cv::NORM_INF), 0.0) << "view " << k << " colour";
    // Depth: the same readings, to float rounding of the millimetres.
    size_t valid_both = 0, valid_one = 0;
    double worst = 0;
    for (int r = 0; r < want.depth.rows; ++r) {
      for (int c = 0; c < want.depth.cols; ++c) {
        const float a = got.depth.at<float>(r, c), b = want.depth.at<float>(r, c);
        const bool va = a > 0, vb = b > 0;
        if (va && vb)
          ++valid_both, worst = std::max(worst, std::fabs(double(a) - b));
        else if (va != vb)
          ++valid_one;
      }
    }
    EXPECT_GT(valid_both, 10000u) << "view " << k;
    EXPECT_EQ(valid_one, 0u) << "view " << k << ": pixels valid in one depth image only";
    EXPECT_LT(worst, 1e-5) << "view " << k << " depth differs by " << worst << " m";
    EXPECT_NEAR(got.intrinsics.fx, want.intrinsics.fx, 1e-9);
  }

  for (std::string w : expected_warnings) {
    // "{i}" stands for frame i's stamp.
    for (size_t open = w.find('{'); open != std::string::npos; open = w.find('{')) {
      const size_t close = w.find('}', open);
      ASSERT_NE(close, std::string::npos) << w;
      const int frame = std::stoi(w.substr(open + 1, close - open - 1));
      ASSERT_LT(static_cast<size_t>(frame), stamps.size());
      w.replace(open, close - open + 1, stampText(stamps[frame]));
    }
    bool found = false;
    for (const auto& got : warnings) found = found || got.find(w) != std::string::npos;
    EXPECT_TRUE(found) << "no view_selector warning containing: " << w;
  }
  if (expected_warnings.empty()) {
    for (const auto& got : warnings) ADD_FAILURE() << "unexpected view_selector warning on a clean bag: " << got;
  }
  if (::testing::Test::HasFailure()) {
    std::string all;
    for (const auto& got : warnings) all += "\n  " + got;
    ADD_FAILURE() << warnings.size() << " view_selector warnings:" << all;
  }

  if (expect_model) {
    ASSERT_TRUE(model_status) << "nothing on model/status";
    EXPECT_EQ(model_status->stage, "done") << model_status->message;
    // Views lost between the stages under load are the stages' concern (issue 13 part 2), not the bag's.
    EXPECT_GE(model_status->views, 2u) << "views in the model";
    EXPECT_GT(model_status->triangles, 10000u);
    bool wrote_mesh = false;
    for (const std::string& path : model_status->output_paths) {
      wrote_mesh =
          wrote_mesh || (path.size() > 9 && path.substr(path.size() - 9) == "model.ply" && std::ifstream(path).good());
    }
    EXPECT_TRUE(wrote_mesh) << "model.ply was not written";
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bag_variant_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
