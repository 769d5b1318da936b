// Checker of views_kept.test: the bag plays faster than the stages run, with a CPU hog beside them;
// every view taken must reach the model and be accounted for in model/status.
#include <signal.h>
#include <algorithm>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/UInt32.h>

#include "kinect3d/ModelStatus.h"
#include "kinect3d/RGBDView.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d/ViewRejected.h"
#include "kinect3d_test/node_pid.h"

namespace {

std::mutex mutex;
std::set<uint32_t> registered_ids;
std::map<uint32_t, ros::WallTime> selected_at;  ///< wall time each view left view_selector (on `views`)
std::vector<double> latency_ms;                 ///< views -> registration/views, per view
std::vector<std::string> rejections;
uint32_t taken = 0;
kinect3d::ModelStatus::ConstPtr model_status;

void onView(const kinect3d::RegisteredView::ConstPtr& view) {
  std::lock_guard<std::mutex> lock(mutex);
  registered_ids.insert(view->view_id);
  auto it = selected_at.find(view->view_id);
  if (it != selected_at.end()) latency_ms.push_back((ros::WallTime::now() - it->second).toSec() * 1e3);
}
void onSelected(const kinect3d::RGBDView::ConstPtr& view) {
  std::lock_guard<std::mutex> lock(mutex);
  selected_at[view->view_id] = ros::WallTime::now();
}
void onTaken(const std_msgs::UInt32::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  taken = msg->data;
}
void onRejected(const kinect3d::ViewRejected::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  rejections.push_back(msg->node + ": view " + std::to_string(msg->view_id) + " " + msg->reason);
}
std::set<std::string> diagnosed;  ///< hardware ids seen on /diagnostics: the stage is up and subscribed
void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& status : msg->status) diagnosed.insert(status.hardware_id);
}
void onStatus(const kinect3d::ModelStatus::ConstPtr& status) {
  std::lock_guard<std::mutex> lock(mutex);
  model_status = status;
}

}  // namespace

TEST(ViewsKept, EveryViewTakenReachesTheModelUnderLoad) {
  ros::NodeHandle nh, pnh("~");
  int views = 0, hog_threads = 2;
  ASSERT_TRUE(pnh.getParam("views", views));
  int min_backlog = 6;
  pnh.getParam("hog_threads", hog_threads);
  pnh.getParam("min_backlog", min_backlog);
  std::string pause_node;
  pnh.getParam("pause_node", pause_node);
  ros::Subscriber selected_sub = nh.subscribe("views", 0, onSelected);
  ros::Subscriber views_sub = nh.subscribe("registration/views", 0, onView);
  ros::Subscriber taken_sub = nh.subscribe("scan/taken", 1, onTaken);
  ros::Subscriber rejected_sub = nh.subscribe("scan/rejected", 100, onRejected);
  ros::Subscriber status_sub = nh.subscribe("model/status", 10, onStatus);

  // The backlog: views taken and not yet out of registration. The stages' old queues held 5 (denoise,
  // superres, registration): a backlog beyond that is what dropped views before.
  size_t max_backlog = 0;
  // A stage that falls behind for certain, on any machine: `pause_node` is stopped (SIGSTOP) until every
  // view is taken, so all of them queue up before it.
  int paused = 0;
  if (!pause_node.empty()) {
    // Once it reports on /diagnostics it has subscribed to its input (a stage stopped before that would
    // never hear of the views published meanwhile).
    ros::Subscriber diagnostics_sub = nh.subscribe("/diagnostics", 50, onDiagnostics);
    const std::string hardware_id = pause_node.substr(pause_node.find_first_not_of('/'));
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
    const auto up = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return diagnosed.count(hardware_id) > 0;
    };
    while (ros::ok() && (!up() || (paused = kinect3d_test::nodePid(pause_node)) == 0) && ros::WallTime::now() < until)
      ros::WallDuration(0.2).sleep();
    ASSERT_GT(paused, 0) << pause_node << " is not running";
    ASSERT_EQ(kill(paused, SIGSTOP), 0);
  }
  // The hog: busy threads at the stages' priority for the whole scan.
  std::atomic<bool> stop{false};
  std::vector<std::thread> hogs;
  for (int i = 0; i < hog_threads; ++i)
    hogs.emplace_back([&stop] {
      volatile double x = 1.0;
      while (!stop) x = x * 1.0000001 + 1e-9;
    });

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(420.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (taken > registered_ids.size()) max_backlog = std::max<size_t>(max_backlog, taken - registered_ids.size());
      if (paused && taken >= static_cast<uint32_t>(views)) {
        kill(paused, SIGCONT);
        paused = 0;
      }
      if (model_status && model_status->stage != "waiting" && model_status->stage != "fusing" &&
          model_status->stage != "meshing")
        break;
    }
    ros::WallDuration(0.2).sleep();
  }
  if (paused) kill(paused, SIGCONT);
  stop = true;
  for (auto& t : hogs) t.join();

  std::lock_guard<std::mutex> lock(mutex);
  RecordProperty("max_backlog", static_cast<int>(max_backlog));
  // Latency of a view through segmentation, denoise, superres and pairwise registration (wall time).
  std::vector<double> sorted = latency_ms;
  std::sort(sorted.begin(), sorted.end());
  if (!sorted.empty()) {
    RecordProperty("median_latency_ms", std::to_string(sorted[sorted.size() / 2]));
    RecordProperty("max_latency_ms", std::to_string(sorted.back()));
    std::printf("views -> registration/views latency over %zu views: median %.0f ms, max %.0f ms\n", sorted.size(),
                sorted[sorted.size() / 2], sorted.back());
  }
  EXPECT_GE(max_backlog, static_cast<size_t>(min_backlog))
      << "the stages kept up with the bag: the test did not load them past a 5-view queue";
  EXPECT_TRUE(rejections.empty()) << rejections.size()
                                  << " views rejected, first: " << (rejections.empty() ? "" : rejections.front());
  EXPECT_EQ(taken, static_cast<uint32_t>(views))
      << "view_selector took " << taken << " of the bag's " << views << " frames (mode every_n 1)";
  EXPECT_EQ(registered_ids.size(), taken) << "views on registration/views of the " << taken << " taken";
  ASSERT_TRUE(model_status) << "nothing on model/status";
  EXPECT_EQ(model_status->stage, "done") << model_status->message;
  EXPECT_EQ(model_status->views_taken, taken);
  EXPECT_TRUE(model_status->missing_views.empty()) << model_status->message;
  EXPECT_TRUE(model_status->rejected_views.empty()) << model_status->message;
  EXPECT_EQ(model_status->views + model_status->unregistered_views.size(), taken) << model_status->message;
  EXPECT_GE(model_status->views, taken * 4 / 5) << model_status->message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "views_kept_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
