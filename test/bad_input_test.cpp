// Checker of bad_input.test: every view-processing node (segmentation, denoise, superres,
// pairwise_registration) is fed the same stream on `bad_views`: a good simulated view, one malformed
// view per kind of fault a user's bag or driver can produce, then a second good view. Each node must
// keep running, pass on exactly the two good views, log an error naming each fault, and report ERROR on
// /diagnostics. A node that crashed or hung on a bad view would never deliver the second good one.
#include <map>
#include <mutex>
#include <set>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/image_encodings.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d/RGBDView.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "ros/conversions.h"

namespace enc = sensor_msgs::image_encodings;

namespace {

const std::vector<std::string> kNodes = {"segmentation", "denoise", "superres", "pairwise_registration"};

std::mutex mutex;
std::map<std::string, std::vector<uint32_t>> delivered;  // node -> view ids it published
std::map<std::string, std::vector<std::string>> errors;  // node -> error messages on /rosout
std::map<std::string, int> worst_level;                  // hardware id -> worst diagnostic level seen
std::map<std::string, std::vector<sensor_msgs::Image::ConstPtr>> debug_images;  // debug topic -> images

void onView(const std::string& node, uint32_t view_id) {
  std::lock_guard<std::mutex> lock(mutex);
  delivered[node].push_back(view_id);
}

void onLog(const rosgraph_msgs::Log::ConstPtr& log) {
  if (log->level < rosgraph_msgs::Log::ERROR) return;
  std::lock_guard<std::mutex> lock(mutex);
  errors[log->name].push_back(log->msg);
}

void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& status : array->status) {
    int& worst = worst_level[status.hardware_id];
    worst = std::max(worst, static_cast<int>(status.level));
  }
}

struct BadView {
  std::string fault;     ///< what is wrong, for the failure message
  std::string expected;  ///< a phrase the node's error must contain
  kinect3d::RGBDView::Ptr view;
};

kinect3d::RGBDView::Ptr copyOf(const kinect3d::RGBDView& good, uint32_t view_id) {
  auto view = boost::make_shared<kinect3d::RGBDView>(good);
  view->view_id = view_id;
  return view;
}

// One malformed copy of `good` per fault; ids from 100 so they cannot be mistaken for good views.
std::vector<BadView> makeBadViews(const kinect3d::RGBDFrame& frame, const std_msgs::Header& header) {
  const kinect3d::RGBDView good = *kinect3d::ros_conversions::viewFromFrame(frame, header, enc::TYPE_16UC1);
  std::vector<BadView> bad;
  uint32_t id = 100;

  auto wrong_depth_encoding = copyOf(good, id++);
  wrong_depth_encoding->depth.encoding = enc::RGB8;
  wrong_depth_encoding->depth.step = wrong_depth_encoding->depth.width * 3;
  wrong_depth_encoding->depth.data.resize(wrong_depth_encoding->depth.step * wrong_depth_encoding->depth.height);
  bad.push_back({"depth encoded rgb8", "unsupported depth encoding 'rgb8'", wrong_depth_encoding});

  auto wrong_color_encoding = copyOf(good, id++);
  wrong_color_encoding->rgb.encoding = enc::TYPE_32FC1;
  bad.push_back({"colour encoded 32FC1", "unsupported colour encoding '32FC1'", wrong_color_encoding});

  auto truncated = copyOf(good, id++);
  truncated->depth.data.resize(truncated->depth.data.size() / 2);
  bad.push_back({"depth data shorter than step x height (a corrupt bag)", "bytes", truncated});

  auto mismatched = copyOf(good, id++);
  cv::Mat small;
  cv::resize(frame.rgb, small, cv::Size(frame.rgb.cols / 2, frame.rgb.rows / 2));
  mismatched->rgb = *kinect3d::ros_conversions::imageFromColor(small, header);
  bad.push_back({"colour half the size of depth", "registered to one pixel grid", mismatched});

  auto no_camera_info = copyOf(good, id++);
  no_camera_info->camera_info = sensor_msgs::CameraInfo();
  bad.push_back({"camera_info all zero", "camera_info missing", no_camera_info});

  auto all_zero = copyOf(good, id++);
  std::fill(all_zero->depth.data.begin(), all_zero->depth.data.end(), 0);
  bad.push_back({"16UC1 depth all zero", "no valid depth", all_zero});

  auto all_nan = copyOf(good, id++);
  cv::Mat nan_depth(frame.depth.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  all_nan->depth = *kinect3d::ros_conversions::imageFromDepth(nan_depth, header, enc::TYPE_32FC1);
  bad.push_back({"32FC1 depth all NaN", "no valid depth", all_nan});

  auto wrong_mask = copyOf(good, id++);
  wrong_mask->mask = wrong_mask->depth;  // 16UC1
  bad.push_back({"mask encoded 16UC1", "mask encoding '16UC1'", wrong_mask});
  return bad;
}

bool contains(const std::vector<std::string>& messages, const std::string& view_id, const std::string& phrase) {
  for (const std::string& m : messages) {
    if (m.find("view " + view_id) != std::string::npos && m.find(phrase) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST(BadInput, EveryNodeRejectsEachFaultByNameAndKeepsTheGoodViews) {
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<kinect3d::RGBDView>("bad_views", 20);
  std::vector<ros::Subscriber> subs;
  for (const auto& [node, topic] : std::vector<std::pair<std::string, std::string>>{
           {"segmentation", "segmentation_out"}, {"denoise", "denoise_out"}, {"superres", "superres"}}) {
    boost::function<void(const kinect3d::RGBDView::ConstPtr&)> callback =
        [node = node](const kinect3d::RGBDView::ConstPtr& v) { onView(node, v->view_id); };
    subs.push_back(nh.subscribe<kinect3d::RGBDView>(topic, 20, callback));
  }
  boost::function<void(const kinect3d::RegisteredView::ConstPtr&)> on_registered =
      [](const kinect3d::RegisteredView::ConstPtr& v) { onView("pairwise_registration", v->view_id); };
  subs.push_back(nh.subscribe<kinect3d::RegisteredView>("registration/views", 20, on_registered));
  // The debug topics are lazy: subscribing here makes the nodes publish them.
  for (const std::string& topic : {"segmentation/mask", "denoise/depth", "denoise/edges", "superres/depth"}) {
    boost::function<void(const sensor_msgs::Image::ConstPtr&)> on_image =
        [topic](const sensor_msgs::Image::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          debug_images[topic].push_back(m);
        };
    subs.push_back(nh.subscribe<sensor_msgs::Image>(topic, 20, on_image));
  }
  subs.push_back(nh.subscribe("/rosout", 200, onLog));
  subs.push_back(nh.subscribe("/diagnostics", 200, onDiagnostics));

  // Two good views of a textured cylinder 24 degrees apart, masked with the simulator's truth.
  kinect3d::TurntableSimulatorParams sim;
  sim.views = 15;
  kinect3d::TurntableSimulator simulator(kinect3d::makeTexturedCylinder(), sim);
  std::vector<kinect3d::RGBDView::Ptr> good;
  for (uint32_t i = 0; i < 2; ++i) {
    kinect3d::SimulatedView s = simulator.renderView(i);
    s.frame.view_id = i;
    s.frame.mask = s.gt_mask;
    std_msgs::Header header;
    header.stamp = ros::Time(1.0 + i);
    header.frame_id = "camera_rgb_optical_frame";
    good.push_back(kinect3d::ros_conversions::viewFromFrame(s.frame, header, enc::TYPE_16UC1));
  }
  std_msgs::Header header = good[0]->header;
  kinect3d::SimulatedView s0 = simulator.renderView(0);
  const std::vector<BadView> bad = makeBadViews(s0.frame, header);

  const ros::WallTime connect_deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::ok() && pub.getNumSubscribers() < kNodes.size() && ros::WallTime::now() < connect_deadline)
    ros::WallDuration(0.1).sleep();
  ASSERT_EQ(pub.getNumSubscribers(), kNodes.size()) << "nodes subscribed to bad_views";
  ros::WallDuration(1.0).sleep();

  // Paced so that no node's input queue overflows: the nodes take well under a second per bad view.
  std::vector<kinect3d::RGBDView::Ptr> stream = {good[0]};
  for (const BadView& b : bad) stream.push_back(b.view);
  stream.push_back(good[1]);
  for (const auto& view : stream) {
    pub.publish(view);
    ros::WallDuration(view->view_id < 100 ? 4.0 : 1.0).sleep();
  }
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(120.0);
  auto all_delivered = [] {
    std::lock_guard<std::mutex> lock(mutex);
    for (const std::string& n : kNodes)
      if (delivered[n].size() < 2) return false;
    return true;
  };
  while (ros::ok() && !all_delivered() && ros::WallTime::now() < deadline) ros::WallDuration(0.2).sleep();
  ros::WallDuration(3.0).sleep();  // late logs, diagnostics and anything extra

  std::lock_guard<std::mutex> lock(mutex);
  // Each good view also appears on the debug topics, in the encoding and size rviz expects.
  const std::map<std::string, std::pair<std::string, uint32_t>> expected_debug = {
      {"segmentation/mask", {enc::MONO8, 640}},
      {"denoise/depth", {enc::TYPE_32FC1, 640}},
      {"denoise/edges", {enc::MONO8, 640}},
      {"superres/depth", {enc::TYPE_32FC1, 1280}}};
  for (const auto& [topic, format] : expected_debug) {
    EXPECT_EQ(debug_images[topic].size(), 2u) << topic;
    for (const auto& image : debug_images[topic]) {
      EXPECT_EQ(image->encoding, format.first) << topic;
      EXPECT_EQ(image->width, format.second) << topic;
    }
  }
  for (const std::string& node : kNodes) {
    EXPECT_EQ(delivered[node], (std::vector<uint32_t>{0, 1})) << node << " must pass on exactly the two good views";
    EXPECT_EQ(worst_level[node], diagnostic_msgs::DiagnosticStatus::ERROR)
        << node << " did not report the rejected views on /diagnostics";
    const auto& messages = errors["/" + node];
    for (const BadView& b : bad) {
      EXPECT_TRUE(contains(messages, std::to_string(b.view->view_id), b.expected))
          << node << " did not log an error naming the fault '" << b.fault << "' (expected '" << b.expected
          << "' for view " << b.view->view_id << "); it logged " << messages.size() << " errors";
    }
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
