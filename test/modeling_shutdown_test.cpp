// Checker of modeling_shutdown.test: the modeling node receives two registered views but no final
// poses (a scan the user stops early); when the node is shut down (rosnode kill, as Ctrl-C does) it
// must build and write the model of what it received, so nothing captured is lost.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>

#include "kinect3d/ModelStatus.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_registration/partial_cloud.h"

namespace {
std::mutex mutex;
kinect3d::ModelStatus::ConstPtr last_status;
void onStatus(const kinect3d::ModelStatus::ConstPtr& s) {
  std::lock_guard<std::mutex> lock(mutex);
  last_status = s;
}
}  // namespace

TEST(ModelingShutdown, ViewsReceivedBeforeShutdownAreWrittenAsAModel) {
  ros::NodeHandle nh, pnh("~");
  std::string output_dir;
  ASSERT_TRUE(pnh.getParam("output_dir", output_dir));
  std::filesystem::remove_all(output_dir);
  ros::Publisher pub = nh.advertise<kinect3d::RegisteredView>("registration/views", 5);
  ros::Subscriber sub = nh.subscribe("model/status", 5, onStatus);
  const ros::WallTime connect = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && pub.getNumSubscribers() == 0 && ros::WallTime::now() < connect) ros::WallDuration(0.1).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u) << "modeling did not subscribe to registration/views";

  kinect3d::TurntableSimulatorParams sim;
  sim.views = 15;
  kinect3d::TurntableSimulator simulator(kinect3d::makeBiscuitBox(), sim);
  for (uint32_t i = 0; i < 2; ++i) {
    kinect3d::SimulatedView view = simulator.renderView(i);
    view.frame.mask = view.gt_mask;
    kinect3d::ViewCloud cloud;
    kinect3d::PartialCloudBuilder().compute(view.frame, cloud);
    kinect3d::RegisteredView msg;
    msg.header.stamp = ros::Time(1.0 + i);
    msg.header.frame_id = "object";
    msg.view_id = i;
    pcl::toROSMsg(cloud, msg.cloud);
    msg.cloud.header.frame_id = "kinect3d_view_" + std::to_string(i);
    msg.pose = tf2::toMsg(view.pose);  // the true pose: registration is not what this test is about
    msg.result.success = true;
    msg.result.status = "ok";
    pub.publish(msg);
    ros::WallDuration(0.5).sleep();
  }
  const ros::WallTime received = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && ros::WallTime::now() < received) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (last_status && last_status->views == 2) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_TRUE(last_status && last_status->views == 2) << "modeling did not report the two views";
    EXPECT_NE(last_status->stage, "done") << "the model was built before shutdown: the test would prove nothing";
  }
  EXPECT_FALSE(std::filesystem::exists(output_dir + "/model.ply"));

  ASSERT_EQ(std::system("rosnode kill /modeling"), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(output_dir + "/poses.txt") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(std::filesystem::exists(output_dir + "/model.ply")) << "no model.ply in " << output_dir;
  EXPECT_GT(std::filesystem::file_size(output_dir + "/model.ply"), 10000u);
  EXPECT_TRUE(std::filesystem::exists(output_dir + "/model_cloud.ply"));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "modeling_shutdown_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
