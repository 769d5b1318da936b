// driver: streams an RGB-D device (kinect3d_capture/rgbd_device.h) on the openni2_launch /
// rgbd_launch topics: <camera>/rgb/image_raw (rgb8), <camera>/rgb/camera_info,
// <camera>/depth_registered/image_raw (16UC1 mm), <camera>/depth_registered/camera_info, plus the
// static tf of the camera frames and /diagnostics. Recordings (sim, dataset, .oni, fakenect) end with
// a latched std_msgs/Empty on <camera>/end_of_stream, which view_selector takes as the end of the scan.
// Parameters: launch/config/driver.yaml.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Empty.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/rgbd_device.h"
#include "ros/conversions.h"

namespace {

using kinect3d::GrabResult;

std::string stripFileUrl(const std::string& url) { return url.rfind("file://", 0) == 0 ? url.substr(7) : url; }

geometry_msgs::TransformStamped frameTransform(const std::string& parent, const std::string& child, double y,
                                               bool optical) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now();
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.y = y;
  // REP 103: optical frames have z forward, x right, y down; body frames x forward, y left, z up.
  if (optical) {
    t.transform.rotation.x = -0.5, t.transform.rotation.y = 0.5, t.transform.rotation.z = -0.5;
    t.transform.rotation.w = 0.5;
  } else {
    t.transform.rotation.w = 1.0;
  }
  return t;
}

class DriverNode {
 public:
  DriverNode() : pnh_("~") {
    pnh_.param<std::string>("backend", backend_, "openni2");
    pnh_.param<std::string>("device", device_, "");
    pnh_.param<std::string>("camera", camera_, "camera");
    std::string mode;
    pnh_.param<std::string>("mode", mode, "");
    pnh_.param("realtime", options_.realtime, true);
    pnh_.param("rate", options_.rate, 30.0);
    std::string rgb_info, depth_info;
    pnh_.param<std::string>("rgb_camera_info", rgb_info, "");
    pnh_.param<std::string>("depth_camera_info", depth_info, "");
    pnh_.param("grab_timeout", grab_timeout_, 1.0);
    pnh_.param("stall_timeout", stall_timeout_, 10.0);
    pnh_.param("wait_for_subscribers", wait_for_subscribers_, false);
    pnh_.param("start_delay", start_delay_, 0.0);
    options_.mode = kinect3d::DeviceMode::parse(mode);
    options_.rgb_camera_info = stripFileUrl(rgb_info);
    options_.depth_camera_info = stripFileUrl(depth_info);
    spec_ = device_.empty() ? backend_ : backend_ + ":" + device_;

    ROS_INFO_STREAM("driver: device " << spec_ << ", mode " << options_.mode.str() << ", realtime " << options_.realtime
                                      << " (rate " << options_.rate << " Hz), camera '" << camera_
                                      << "', rgb_camera_info '" << options_.rgb_camera_info << "', depth_camera_info '"
                                      << options_.depth_camera_info << "', grab_timeout " << grab_timeout_
                                      << " s, stall_timeout " << stall_timeout_ << " s, wait_for_subscribers "
                                      << wait_for_subscribers_);

    rgb_frame_ = camera_ + "_rgb_optical_frame";
    rgb_pub_ = nh_.advertise<sensor_msgs::Image>(camera_ + "/rgb/image_raw", 2);
    rgb_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>(camera_ + "/rgb/camera_info", 2);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>(camera_ + "/depth_registered/image_raw", 2);
    depth_info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>(camera_ + "/depth_registered/camera_info", 2);
    end_pub_ = nh_.advertise<std_msgs::Empty>(camera_ + "/end_of_stream", 1, true);
    ROS_INFO_STREAM("driver: publishing " << rgb_pub_.getTopic() << ", " << depth_pub_.getTopic() << " (16UC1 mm), "
                                          << rgb_info_pub_.getTopic() << ", " << depth_info_pub_.getTopic() << ", "
                                          << end_pub_.getTopic());

    // rgbd_launch's default frame layout: camera_link -> {rgb, depth}_frame -> *_optical_frame.
    const std::string link = camera_ + "_link";
    tf_.sendTransform(std::vector<geometry_msgs::TransformStamped>{
        frameTransform(link, camera_ + "_rgb_frame", -0.045, false),
        frameTransform(camera_ + "_rgb_frame", rgb_frame_, 0, true),
        frameTransform(link, camera_ + "_depth_frame", -0.02, false),
        frameTransform(camera_ + "_depth_frame", camera_ + "_depth_optical_frame", 0, true)});

    updater_.setHardwareID(spec_);
    updater_.add("device", this, &DriverNode::diagnose);
    rate_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
        camera_ + "/rgb/image_raw", updater_,
        diagnostic_updater::FrequencyStatusParam(&min_rate_, &max_rate_, 0.2, 10));
    diag_timer_ =
        nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
  }

  /// Streams until shutdown, the end of a recording, or a fault. Returns the process exit code.
  int run() {
    try {
      device_ptr_ = kinect3d::createDevice(spec_, options_);
      device_ptr_->setWarningHandler([](const std::string& w) { ROS_WARN_STREAM("driver: " << w); });
      setState("opening");
      device_ptr_->open();
      const kinect3d::CameraIntrinsics k = device_ptr_->intrinsics();
      ROS_INFO_STREAM("driver: opened " << device_ptr_->description() << ": " << k.width << "x" << k.height << ", fx "
                                        << k.fx << " fy " << k.fy << " cx " << k.cx << " cy " << k.cy);
      min_rate_ = max_rate_ = options_.rate;
      if (device_ptr_->isLive()) min_rate_ = 0.5 * 30.0, max_rate_ = 1.5 * 30.0;
      waitBeforeStreaming();
      if (!ros::ok()) return 0;
      device_ptr_->start();
      setState("streaming");
      ros::WallTime last_frame = ros::WallTime::now();
      kinect3d::RGBDFrame frame;
      while (ros::ok()) {
        const GrabResult r = device_ptr_->grab(&frame, grab_timeout_);
        if (r == GrabResult::kFrame) {
          if (timeouts_in_row_) setState("streaming"), timeouts_in_row_ = 0;
          publish(frame);
          last_frame = ros::WallTime::now();
          continue;
        }
        if (r == GrabResult::kEndOfStream) {
          setState("end of recording");
          ROS_INFO_STREAM("driver: " << device_ptr_->description() << " ended after " << frames_ << " frames");
          end_pub_.publish(std_msgs::Empty());
          break;
        }
        const double silent = (ros::WallTime::now() - last_frame).toSec();
        setState("stalled");
        ++timeouts_;
        ++timeouts_in_row_;
        ROS_WARN_STREAM_THROTTLE(5.0, "driver: no frame from " << device_ptr_->description() << " for " << silent
                                                               << " s (unplugged or stalled?)");
        if (stall_timeout_ > 0 && silent > stall_timeout_) {
          ROS_ERROR_STREAM("driver: " << device_ptr_->description() << " delivered no frame for " << silent
                                      << " s; giving up (stall_timeout " << stall_timeout_ << " s)");
          device_ptr_->stop();
          return 1;
        }
      }
      device_ptr_->stop();
      if (state() == "end of recording") ros::waitForShutdown();  // keep the latched end and tf for late joiners
      return 0;
    } catch (const kinect3d::InputError& e) {
      setState(std::string("error: ") + e.what());
      ROS_ERROR_STREAM("driver: " << e.what());
      updater_.force_update();
      return 1;
    }
  }

 private:
  void setState(const std::string& s) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = s;
  }
  std::string state() {
    std::lock_guard<std::mutex> lock(state_mutex_);
    return state_;
  }

  void waitBeforeStreaming() {
    if (start_delay_ > 0) ros::WallDuration(start_delay_).sleep();
    if (!wait_for_subscribers_) return;
    setState("waiting for subscribers");
    ROS_INFO_STREAM("driver: waiting for subscribers on " << rgb_pub_.getTopic() << " and " << depth_pub_.getTopic());
    while (ros::ok() && (rgb_pub_.getNumSubscribers() == 0 || depth_pub_.getNumSubscribers() == 0 ||
                         rgb_info_pub_.getNumSubscribers() == 0)) {
      ros::WallDuration(0.05).sleep();
    }
    ros::WallDuration(1.0).sleep();  // let other subscribers' connections (e.g. rosbag record's) finish
  }

  void publish(const kinect3d::RGBDFrame& frame) {
    std_msgs::Header header;
    header.stamp = ros::Time::now();
    header.frame_id = rgb_frame_;
    header.seq = static_cast<uint32_t>(frames_);
    const sensor_msgs::CameraInfo info = kinect3d::ros_conversions::toCameraInfo(frame.intrinsics, header);
    rgb_pub_.publish(kinect3d::ros_conversions::imageFromColor(frame.rgb, header));
    depth_pub_.publish(kinect3d::ros_conversions::imageFromDepth(frame.depth, header, "16UC1"));
    rgb_info_pub_.publish(info);
    depth_info_pub_.publish(info);
    rate_->tick();
    ++frames_;
    last_stamp_ = header.stamp;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const std::string state = this->state();
    if (state.rfind("error", 0) == 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, state);
    } else if (state == "stalled") {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no frames (stalled or unplugged)");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, state);
    }
    stat.add("device", spec_);
    stat.add("frames", frames_.load());
    stat.add("timeouts", timeouts_.load());
    stat.add("last stamp", last_stamp_.toSec());
  }

  ros::NodeHandle nh_, pnh_;
  std::string backend_, device_, camera_, spec_, rgb_frame_;
  kinect3d::DeviceOptions options_;
  double grab_timeout_ = 1.0, stall_timeout_ = 10.0, start_delay_ = 0.0;
  bool wait_for_subscribers_ = false;
  size_t timeouts_in_row_ = 0;
  std::unique_ptr<kinect3d::RGBDDevice> device_ptr_;
  ros::Publisher rgb_pub_, rgb_info_pub_, depth_pub_, depth_info_pub_, end_pub_;
  tf2_ros::StaticTransformBroadcaster tf_;
  diagnostic_updater::Updater updater_;
  double min_rate_ = 30.0, max_rate_ = 30.0;
  std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic> rate_;
  ros::WallTimer diag_timer_;
  std::atomic<size_t> frames_{0}, timeouts_{0};
  ros::Time last_stamp_;
  std::mutex state_mutex_;  // state_ is written by the streaming thread, read by the diagnostics timer
  std::string state_ = "starting";
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "driver");
  ros::AsyncSpinner spinner(1);  // diagnostics timer while the main thread streams
  spinner.start();
  int code = 1;
  try {
    DriverNode node;
    code = node.run();
  } catch (const kinect3d::InputError& e) {
    ROS_ERROR_STREAM("driver: " << e.what());
  }
  ros::shutdown();
  return code;
}
