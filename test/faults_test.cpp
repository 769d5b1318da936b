// Checker of faults.test: kills denoise and then pairwise_registration (SIGKILL, as a crash) in the
// middle of a replayed scan and checks what the respawned graph builds.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <set>

#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "kinect3d/ModelStatus.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/node_pid.h"

namespace {

std::mutex mutex;
std::map<uint32_t, kinect3d::RegisteredView::ConstPtr> registered;  ///< by view id, success or not
std::vector<uint32_t> arrival;                                      ///< ids in arrival order
kinect3d::ModelStatus::ConstPtr model_status;

void onView(const kinect3d::RegisteredView::ConstPtr& view) {
  std::lock_guard<std::mutex> lock(mutex);
  registered[view->view_id] = view;
  arrival.push_back(view->view_id);
}
void onStatus(const kinect3d::ModelStatus::ConstPtr& status) {
  std::lock_guard<std::mutex> lock(mutex);
  model_status = status;
}

size_t arrived() {
  std::lock_guard<std::mutex> lock(mutex);
  return arrival.size();
}

bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    if (done()) return true;
    ros::WallDuration(0.2).sleep();
  }
  return done();
}

/// SIGKILL to `node`, then waits for roslaunch to respawn it (a new pid).
void killAndWaitRespawn(const std::string& node) {
  const int pid = kinect3d_test::nodePid(node);
  ASSERT_GT(pid, 0) << node << " is not running";
  ASSERT_EQ(kill(pid, SIGKILL), 0) << "kill " << pid;
  ROS_INFO_STREAM("faults_test: killed " << node << " (pid " << pid << ") after " << arrived() << " views");
  int respawned = 0;
  EXPECT_TRUE(waitFor(
      [&] {
        respawned = kinect3d_test::nodePid(node);
        return respawned > 0 && respawned != pid;
      },
      60.0))
      << node << " was not respawned";
  ROS_INFO_STREAM("faults_test: " << node << " respawned as pid " << respawned);
}

}  // namespace

TEST(Faults, ModelComesOutAfterDenoiseAndRegistrationAreKilled) {
  ros::NodeHandle nh, pnh("~");
  std::string scan;
  int views = 0;
  ASSERT_TRUE(pnh.getParam("scan", scan));
  ASSERT_TRUE(pnh.getParam("views", views));
  ros::Subscriber views_sub = nh.subscribe("registration/views", 0, onView);
  ros::Subscriber status_sub = nh.subscribe("model/status", 10, onStatus);

  ASSERT_TRUE(waitFor([] { return arrived() >= 3; }, 240.0)) << "views did not reach registration/views";
  killAndWaitRespawn("/denoise");
  const size_t after_denoise = arrived();
  ASSERT_TRUE(waitFor([&] { return arrived() >= after_denoise + 2; }, 180.0))
      << "no views reached registration after denoise respawned";
  killAndWaitRespawn("/pairwise_registration");
  const size_t before_registration_kill = arrived();
  std::set<uint32_t> before_kill;
  {
    std::lock_guard<std::mutex> lock(mutex);
    before_kill.insert(arrival.begin(), arrival.end());
  }

  ASSERT_TRUE(waitFor(
      [] {
        std::lock_guard<std::mutex> lock(mutex);
        return model_status && (model_status->stage == "done" || model_status->stage == "incomplete" ||
                                model_status->stage == "failed");
      },
      300.0))
      << "no model built after the kills";
  ros::WallDuration(1.0).sleep();

  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_NE(model_status->stage, "failed") << model_status->message;
  EXPECT_EQ(model_status->views_taken, static_cast<uint32_t>(views)) << model_status->message;
  // The account is whole: every view taken is in the model, not registered, rejected or missing.
  const std::set<uint32_t> unregistered(model_status->unregistered_views.begin(),
                                        model_status->unregistered_views.end());
  const std::set<uint32_t> rejected(model_status->rejected_views.begin(), model_status->rejected_views.end());
  const std::set<uint32_t> missing(model_status->missing_views.begin(), model_status->missing_views.end());
  EXPECT_EQ(model_status->views + unregistered.size() + rejected.size() + missing.size(), model_status->views_taken)
      << model_status->message;
  // Every view registered (before the kills and after the respawns) is in the model.
  size_t registered_ok = 0;
  for (const auto& [id, view] : registered) {
    if (!view->result.success) continue;
    ++registered_ok;
    EXPECT_FALSE(missing.count(id) || rejected.count(id) || unregistered.count(id))
        << "view " << id << " was registered but is not in the model: " << model_status->message;
  }
  EXPECT_EQ(model_status->views, registered_ok) << model_status->message;
  // A missing view never reached registration.
  for (uint32_t id : missing) EXPECT_FALSE(registered.count(id)) << "view " << id << " reported missing";
  EXPECT_EQ(model_status->stage, missing.empty() ? "done" : "incomplete") << model_status->message;

  // Views registered after the respawned registration continue the same object frame: near the truth.
  kinect3d::ViewsFolder truth(scan);
  int after_respawn = 0;
  for (size_t i = before_registration_kill; i < arrival.size(); ++i) {
    const auto& view = registered[arrival[i]];
    if (!view->result.success || before_kill.count(view->view_id)) continue;
    ++after_respawn;
    Eigen::Isometry3d pose;
    tf2::fromMsg(view->pose, pose);
    const Eigen::Isometry3d expected = *truth.groundTruth(view->view_id);
    const double deg = Eigen::AngleAxisd(expected.rotation().transpose() * pose.rotation()).angle() * 180.0 / M_PI;
    EXPECT_LT(deg, 5.0) << "view " << view->view_id << " after the respawn of pairwise_registration is " << deg
                        << " deg from the truth (a new object frame?)";
  }
  EXPECT_GE(after_respawn, 1) << "no view registered after pairwise_registration respawned";
  RecordProperty("views_in_model", static_cast<int>(model_status->views));
  RecordProperty("missing", static_cast<int>(missing.size()));
  RecordProperty("after_respawn", after_respawn);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "faults_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
