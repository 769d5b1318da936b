// Checker of view_selector_end.test: when a scan ends with view_selector's shipped defaults
// (launch/config/view_selector.yaml, as live.launch and sim.launch load them).
//  - sim_time true (a bag played with its clock): frames stopping for twice `idle_timeout` while the
//    clock goes on (a slow rate, then a paused bag) do not end the scan and the next frame is a view;
//    the clock going silent (rosbag play exited) ends it, after `idle_timeout`, not before.
//  - sim_time false (live capture): frames stopping for as long never end the scan; capture/finish does.
// This test publishes the camera topics (and /clock) itself, so the pauses are exact.
#include <algorithm>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Empty.h>
#include <std_srvs/Trigger.h>

#include "kinect3d/RGBDView.h"

namespace {

constexpr int kWidth = 160, kHeight = 120;

struct Collected {
  std::mutex mutex;
  std::vector<uint32_t> view_ids;
  int complete = 0;
  ros::WallTime complete_at;
};

/// The publishers of a driver: rgb8, 16UC1 depth (a plane at 0.8 m) and camera_info, all with one stamp.
class FakeCamera {
 public:
  explicit FakeCamera(ros::NodeHandle& nh)
      : rgb_(nh.advertise<sensor_msgs::Image>("camera/rgb/image_raw", 5)),
        depth_(nh.advertise<sensor_msgs::Image>("camera/depth_registered/image_raw", 5)),
        info_(nh.advertise<sensor_msgs::CameraInfo>("camera/rgb/camera_info", 5)) {}

  bool connected() const {
    return rgb_.getNumSubscribers() > 0 && depth_.getNumSubscribers() > 0 && info_.getNumSubscribers() > 0;
  }

  void publish(const ros::Time& stamp) {
    sensor_msgs::Image rgb;
    rgb.header.stamp = stamp;
    rgb.header.frame_id = "camera_rgb_optical_frame";
    rgb.width = kWidth, rgb.height = kHeight, rgb.encoding = "rgb8", rgb.step = 3 * kWidth;
    rgb.data.assign(rgb.step * kHeight, 0);
    for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = static_cast<uint8_t>((i * 37) % 251);
    sensor_msgs::Image depth;
    depth.header = rgb.header;
    depth.width = kWidth, depth.height = kHeight, depth.encoding = "16UC1", depth.step = 2 * kWidth;
    depth.data.assign(depth.step * kHeight, 0);
    for (size_t i = 0; i < depth.data.size(); i += 2) depth.data[i] = 800 & 0xff, depth.data[i + 1] = 800 >> 8;
    sensor_msgs::CameraInfo info;
    info.header = rgb.header;
    info.width = kWidth, info.height = kHeight, info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    info.K = {130.0, 0.0, kWidth / 2.0, 0.0, 130.0, kHeight / 2.0, 0.0, 0.0, 1.0};
    info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
    info.P = {130.0, 0.0, kWidth / 2.0, 0.0, 0.0, 130.0, kHeight / 2.0, 0.0, 0.0, 0.0, 1.0, 0.0};
    rgb_.publish(rgb);
    depth_.publish(depth);
    info_.publish(info);
  }

 private:
  ros::Publisher rgb_, depth_, info_;
};

/// /clock as rosbag play publishes it: 100 Hz, advancing while playing, the same time while paused,
/// nothing once stopped (the player exited).
class FakeClock {
 public:
  enum class State { kPlaying, kPaused, kStopped };

  explicit FakeClock(ros::NodeHandle& nh) : pub_(nh.advertise<rosgraph_msgs::Clock>("/clock", 1)) {
    thread_ = std::thread([this] {
      while (!quit_) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (state_ == State::kPlaying) now_ += ros::Duration(0.01);
          if (state_ != State::kStopped) {
            rosgraph_msgs::Clock c;
            c.clock = now_;
            pub_.publish(c);
          }
        }
        ros::WallDuration(0.01).sleep();
      }
    });
  }
  ~FakeClock() {
    quit_ = true;
    thread_.join();
  }
  void set(State s) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = s;
  }
  ros::Time now() {
    std::lock_guard<std::mutex> lock(mutex_);
    return now_;
  }

 private:
  ros::Publisher pub_;
  std::mutex mutex_;
  State state_ = State::kPlaying;
  ros::Time now_{1000.0};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

bool waitFor(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < deadline) {
    if (done()) return true;
    ros::WallDuration(0.05).sleep();
  }
  return done();
}

}  // namespace

TEST(ViewSelectorEnd, ShippedDefaults) {
  ros::NodeHandle nh, pnh("~");
  bool sim_time = false;
  ASSERT_TRUE(pnh.getParam("sim_time", sim_time));
  double idle_timeout = -1.0;
  ASSERT_TRUE(nh.getParam("view_selector/idle_timeout", idle_timeout)) << "view_selector.yaml not loaded";
  if (sim_time) ASSERT_GT(idle_timeout, 0.0) << "under sim time the end of the bag must end the scan";
  // Frames stop for longer than any timeout would allow (twice idle_timeout, at least 6 s).
  const double pause = std::max({2.0 * idle_timeout, idle_timeout + 3.0, 6.0});

  Collected c;
  ros::Subscriber views_sub = nh.subscribe<kinect3d::RGBDView>("views", 10, [&](const kinect3d::RGBDView::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(c.mutex);
    c.view_ids.push_back(m->view_id);
  });
  ros::Subscriber complete_sub =
      nh.subscribe<std_msgs::Empty>("scan/complete", 1, [&](const std_msgs::Empty::ConstPtr&) {
        std::lock_guard<std::mutex> lock(c.mutex);
        if (c.complete++ == 0) c.complete_at = ros::WallTime::now();
      });
  auto views = [&] {
    std::lock_guard<std::mutex> lock(c.mutex);
    return c.view_ids.size();
  };
  auto completed = [&] {
    std::lock_guard<std::mutex> lock(c.mutex);
    return c.complete > 0;
  };
  ros::AsyncSpinner spinner(2);
  spinner.start();

  std::unique_ptr<FakeClock> clock;
  if (sim_time) clock = std::make_unique<FakeClock>(nh);
  auto stamp = [&] { return clock ? clock->now() : ros::Time::now(); };
  FakeCamera camera(nh);
  ASSERT_TRUE(waitFor([&] { return camera.connected() && views_sub.getNumPublishers() > 0; }, 60.0))
      << "view_selector did not subscribe to the camera topics";
  ros::WallDuration(0.5).sleep();

  for (size_t k = 0; k < 2; ++k) {
    camera.publish(stamp());
    ASSERT_TRUE(waitFor([&] { return views() == k + 1; }, 10.0)) << "frame " << k << " was not taken as a view";
    ros::WallDuration(1.0).sleep();
  }

  // No frames: half the pause with the clock going on (a slow bag), half with it stalled (a paused bag).
  ros::WallDuration(pause / 2).sleep();
  if (clock) clock->set(FakeClock::State::kPaused);
  ros::WallDuration(pause / 2).sleep();
  EXPECT_FALSE(completed()) << "the scan ended after " << pause << " s without frames (idle_timeout " << idle_timeout
                            << " s, sim time " << sim_time << "): a slow or paused scan must go on";
  if (clock) clock->set(FakeClock::State::kPlaying);
  camera.publish(stamp());
  EXPECT_TRUE(waitFor([&] { return views() == 3; }, 10.0)) << "the frame after the pause was not taken";

  if (sim_time) {
    // rosbag play exits: the clock goes silent, and the scan ends idle_timeout later.
    ros::WallDuration(0.5).sleep();
    const ros::WallTime stopped = ros::WallTime::now();
    clock->set(FakeClock::State::kStopped);
    ASSERT_TRUE(waitFor(completed, idle_timeout + 5.0)) << "the end of the bag did not end the scan";
    std::lock_guard<std::mutex> lock(c.mutex);
    const double after = (c.complete_at - stopped).toSec();
    EXPECT_GE(after, idle_timeout - 0.1) << "ended before the clock had been silent for idle_timeout";
    EXPECT_LE(after, idle_timeout + 2.0);
  } else {
    ros::WallDuration(pause).sleep();
    EXPECT_FALSE(completed()) << "live capture ended by itself after " << pause << " s without frames";
    std_srvs::Trigger finish;
    ASSERT_TRUE(ros::service::call("capture/finish", finish));
    EXPECT_TRUE(finish.response.success) << finish.response.message;
    EXPECT_TRUE(waitFor(completed, 5.0)) << "capture/finish did not end the scan";
  }
  std::lock_guard<std::mutex> lock(c.mutex);
  EXPECT_EQ(c.view_ids, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(c.complete, 1);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "view_selector_end_test");
  return RUN_ALL_TESTS();
}
