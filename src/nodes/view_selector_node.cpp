// view_selector: the only node that synchronises the raw driver topics. It pairs
// <camera>/rgb/image_raw, <camera>/depth_registered/image_raw and <camera>/rgb/camera_info with
// message_filters' ApproximateTime policy (max_interval), warns when a pair's stamps differ by more
// than sync_warning (10 ms), and emits the chosen frames as kinect3d/RGBDView on `views`:
//   mode manual    on the `capture_view` service (kinect3d/CaptureView) or a key press (space/enter;
//                  'q' finishes) when stdin is a terminal (rosrun, or launch-prefix "xterm -e")
//   mode every_n   every n-th synchronised frame, starting with the first
//   mode interval  the first frame at least `interval` seconds after the previous view
// up to `views` views. Then it publishes `scan/complete` (std_msgs/Empty, latched), also on the
// `capture/finish` service (std_srvs/Trigger), at the driver's <camera>/end_of_stream (a recording
// ended), and, under /use_sim_time (a bag played with --clock), when /clock has been silent for
// `idle_timeout` wall-clock seconds after the first frame: rosbag play exits at the end of the bag,
// and until then it publishes the clock, also between a slow bag's frames and while paused, so neither
// ends the scan. Frames pausing never end a scan by themselves: a live user repositioning the object,
// or stages too busy to keep up, must not cut it short. Every frame that cannot
// become a view gets a warning naming its topic and stamp (ros/frame_stream_monitor.h: frames missing
// from a topic, a frame without depth or camera_info, a frame the conversion rejects), and the scan goes
// on: a view that was due on a rejected frame is taken from the next good one. Other drivers' and
// datasets' topics are remapped onto the three names above (launch/includes/pipeline.launch.xml).
// `scan/taken` (std_msgs/UInt32, latched) counts the views taken so far (ids 0 .. n-1): the stages
// downstream account for each.
// Parameters: launch/config/view_selector.yaml.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Empty.h>
#include <std_msgs/UInt32.h>
#include <std_srvs/Trigger.h>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/CaptureView.h"
#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/error.h"
#include "ros/conversions.h"
#include "ros/frame_stream_monitor.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

using kinect3d::FrameStreamMonitor;
using kinect3d::WarningLimiter;
using Policy =
    message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>;

class ViewSelectorNode : public kinect3d::ros_stage::Stage {
 public:
  ViewSelectorNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    pnh_.param<std::string>("camera", camera_, "camera");
    pnh_.param<std::string>("mode", mode_, "every_n");
    pnh_.param("every_n", every_n_, 30);
    pnh_.param("interval", interval_, 1.0);
    pnh_.param("views", views_, 24);
    pnh_.param("max_interval", max_interval_, 0.02);
    pnh_.param("sync_warning", sync_warning_, 0.010);
    pnh_.param("queue_size", queue_size_, 10);
    pnh_.param("keyboard", keyboard_, true);
    pnh_.param("idle_timeout", idle_timeout_, 5.0);
    pnh_.param<std::string>("depth_encoding", depth_encoding_, "32FC1");
    // Views taken so far in this launch, kept on the parameter server at each view: a respawned
    // view_selector numbers on rather than starting a new scan (launch files set it to 0 at launch).
    int taken_so_far = 0;
    pnh_.param("scan_views_taken", taken_so_far, 0);
    if (taken_so_far > 0) {
      taken_ = static_cast<size_t>(taken_so_far);
      ROS_WARN_STREAM("view_selector: started in the middle of a scan (" << taken_ << " views taken): the next view is "
                                                                         << taken_);
    }
    if (mode_ != "manual" && mode_ != "every_n" && mode_ != "interval") {
      throw kinect3d::InputError("view_selector: mode '" + mode_ + "' unknown; use manual, every_n or interval");
    }
    if (every_n_ < 1) throw kinect3d::InputError("view_selector: every_n must be >= 1");
    if (views_ < 1) throw kinect3d::InputError("view_selector: views must be >= 1");
    if (depth_encoding_ != "32FC1" && depth_encoding_ != "16UC1") {
      throw kinect3d::InputError("view_selector: depth_encoding must be 32FC1 or 16UC1");
    }

    rgb_sub_.subscribe(nh_, camera_ + "/rgb/image_raw", queue_size_);
    depth_sub_.subscribe(nh_, camera_ + "/depth_registered/image_raw", queue_size_);
    info_sub_.subscribe(nh_, camera_ + "/rgb/camera_info", queue_size_);
    // The monitor sees each message before the synchroniser does (callbacks run in registration order).
    FrameStreamMonitor::Params monitor_params;
    monitor_params.max_interval = max_interval_;
    monitor_ = std::make_unique<FrameStreamMonitor>(
        std::vector<std::string>{rgb_sub_.getTopic(), depth_sub_.getTopic(), info_sub_.getTopic()}, monitor_params);
    rgb_sub_.registerCallback([this](const sensor_msgs::ImageConstPtr& m) { onMessage(0, m->header.stamp); });
    depth_sub_.registerCallback([this](const sensor_msgs::ImageConstPtr& m) { onMessage(1, m->header.stamp); });
    info_sub_.registerCallback([this](const sensor_msgs::CameraInfoConstPtr& m) { onMessage(2, m->header.stamp); });
    sync_ =
        std::make_unique<message_filters::Synchronizer<Policy>>(Policy(queue_size_), rgb_sub_, depth_sub_, info_sub_);
    sync_->getPolicy()->setMaxIntervalDuration(ros::Duration(max_interval_));
    sync_->registerCallback(&ViewSelectorNode::onFrame, this);
    end_sub_ = nh_.subscribe(camera_ + "/end_of_stream", 1, &ViewSelectorNode::onEndOfStream, this);
    if (ros::Time::isSimTime()) clock_sub_ = nh_.subscribe("/clock", 1, &ViewSelectorNode::onClock, this);

    views_pub_ = nh_.advertise<kinect3d::RGBDView>("views", kinect3d::ros_conversions::kViewQueueSize);
    taken_pub_ = nh_.advertise<std_msgs::UInt32>("scan/taken", 1, true);
    if (taken_ > 0) {
      std_msgs::UInt32 taken;
      taken.data = static_cast<uint32_t>(taken_);
      taken_pub_.publish(taken);
    }
    complete_pub_ = nh_.advertise<std_msgs::Empty>("scan/complete", 1, true);
    capture_srv_ = nh_.advertiseService("capture_view", &ViewSelectorNode::onCaptureView, this);
    finish_srv_ = nh_.advertiseService("capture/finish", &ViewSelectorNode::onFinish, this);

    ROS_INFO_STREAM("view_selector: mode "
                    << mode_ << " (every_n " << every_n_ << ", interval " << interval_ << " s), views " << views_
                    << ", max_interval " << max_interval_ << " s, sync_warning " << sync_warning_ << " s, queue_size "
                    << queue_size_ << ", idle_timeout " << idle_timeout_ << " s, depth_encoding " << depth_encoding_);
    ROS_INFO_STREAM("view_selector: synchronising " << rgb_sub_.getTopic() << ", " << depth_sub_.getTopic() << ", "
                                                    << info_sub_.getTopic() << "; publishing " << views_pub_.getTopic()
                                                    << " and " << complete_pub_.getTopic() << "; services "
                                                    << capture_srv_.getService() << ", " << finish_srv_.getService());

    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(nh_, pnh_, "view_selector", "view selection",
                                                                           this, &ViewSelectorNode::diagnose);
    timer_ = nh_.createWallTimer(ros::WallDuration(0.5), &ViewSelectorNode::onTimer, this);

    if (mode_ == "manual" && keyboard_ && isatty(STDIN_FILENO)) {
      ROS_INFO("view_selector: press space or enter to take a view, q to finish the scan");
      keyboard_thread_ = std::thread(&ViewSelectorNode::readKeys, this);
    } else if (mode_ == "manual") {
      ROS_INFO_STREAM("view_selector: manual mode; call " << capture_srv_.getService()
                                                          << " (stdin is not a terminal, so no key presses)");
    }
  }

  ~ViewSelectorNode() override {
    stop_keyboard_ = true;
    if (keyboard_thread_.joinable()) keyboard_thread_.join();
  }

 private:
  void onFrame(const sensor_msgs::ImageConstPtr& rgb, const sensor_msgs::ImageConstPtr& depth,
               const sensor_msgs::CameraInfoConstPtr& info) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!complete_) {
      report(monitor_->matched({rgb->header.stamp.toSec(), depth->header.stamp.toSec(), info->header.stamp.toSec()}));
    }
    const double skew = std::fabs((rgb->header.stamp - depth->header.stamp).toSec());
    if (skew > sync_warning_) {
      ++skewed_;
      ROS_WARN_STREAM_THROTTLE(5.0, "view_selector: " << rgb_sub_.getTopic() << " and " << depth_sub_.getTopic()
                                                      << " stamps differ by " << skew * 1e3 << " ms (> "
                                                      << sync_warning_ * 1e3 << " ms); is the driver synchronised?");
    }
    const size_t index = frames_++;
    latest_rgb_ = rgb, latest_depth_ = depth, latest_info_ = info;
    if (complete_ || mode_ == "manual") return;
    bool take = false;
    if (mode_ == "every_n") {
      take = index % static_cast<size_t>(every_n_) == 0 || retry_;
    } else {
      take = taken_ == 0 || (rgb->header.stamp - last_view_stamp_).toSec() >= interval_;
    }
    // A view due on a frame the conversion rejects is taken from the next good frame.
    if (take) retry_ = !takeView(rgb, depth, info).empty();
  }

  /// Any message on the synchronised topics (before the synchroniser); takes mutex_.
  void onMessage(size_t index, const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!complete_) report(monitor_->received(index, stamp.toSec()));
  }

  /// Logs the monitor's events, at most a few per topic and kind every 10 s; caller holds mutex_.
  void report(const std::vector<FrameStreamMonitor::Event>& events) {
    for (const auto& e : events) {
      size_t held_back = 0;
      if (!limiter_.allow(e.topic + std::to_string(e.kind), ros::WallTime::now().toSec(), &held_back)) continue;
      ROS_WARN_STREAM("view_selector: " << e.text
                                        << (held_back ? " (" + std::to_string(held_back) + " like it not shown)" : ""));
    }
  }

  /// Publishes a view from the frame; caller holds mutex_. Returns the message on failure, "" on success.
  std::string takeView(const sensor_msgs::ImageConstPtr& rgb, const sensor_msgs::ImageConstPtr& depth,
                       const sensor_msgs::CameraInfoConstPtr& info) {
    kinect3d::RGBDFrame frame;
    try {
      frame = kinect3d::ros_conversions::frameFromImages(*rgb, *depth, *info);
    } catch (const kinect3d::InputError& e) {
      ++failures_;
      std::ostringstream text;
      text.setf(std::ios::fixed);
      text.precision(3);
      text << "frame at stamp " << rgb->header.stamp.toSec() << " on " << rgb_sub_.getTopic() << " / "
           << depth_sub_.getTopic() << " / " << info_sub_.getTopic() << " rejected, not taken as view " << taken_
           << ": " << e.what();
      size_t held_back = 0;
      if (limiter_.allow("rejected", ros::WallTime::now().toSec(), &held_back)) {
        ROS_WARN_STREAM("view_selector: "
                        << text.str() << (held_back ? " (" + std::to_string(held_back) + " like it not shown)" : ""));
      }
      return text.str();
    }
    frame.view_id = static_cast<uint32_t>(taken_);
    frame.steps.push_back("view_selector:" + mode_);
    std_msgs::Header header = rgb->header;
    views_pub_.publish(kinect3d::ros_conversions::viewFromFrame(frame, header, depth_encoding_));
    last_view_stamp_ = rgb->header.stamp;
    ++taken_;
    std_msgs::UInt32 taken;
    taken.data = static_cast<uint32_t>(taken_);
    taken_pub_.publish(taken);
    pnh_.setParam("scan_views_taken", static_cast<int>(taken_));
    ROS_INFO_STREAM("view_selector: view " << frame.view_id << " taken (" << taken_ << "/" << views_ << ")");
    if (taken_ >= static_cast<size_t>(views_)) complete("view budget of " + std::to_string(views_) + " reached");
    return "";
  }

  /// Publishes scan/complete once; caller holds mutex_.
  void complete(const std::string& why) {
    if (complete_) return;
    report(monitor_->flush());
    complete_ = true;
    ROS_INFO_STREAM("view_selector: scan complete with " << taken_ << " views: " << why);
    complete_pub_.publish(std_msgs::Empty());
  }

  bool captureNow(std::string* message, uint32_t* view_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (complete_) {
      *message = "scan already complete (" + std::to_string(taken_) + " views)";
      return false;
    }
    if (!latest_rgb_) {
      *message = "no synchronised frame received yet on " + rgb_sub_.getTopic() + " / " + depth_sub_.getTopic();
      return false;
    }
    *view_id = static_cast<uint32_t>(taken_);
    const std::string failure = takeView(latest_rgb_, latest_depth_, latest_info_);
    *message = failure.empty() ? "ok" : failure;
    return failure.empty();
  }

  bool onCaptureView(kinect3d::CaptureView::Request&, kinect3d::CaptureView::Response& res) {
    res.success = captureNow(&res.message, &res.view_id);
    if (!res.success) ROS_WARN_STREAM("view_selector: capture_view: " << res.message);
    return true;
  }

  bool onFinish(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    res.success = !complete_;
    res.message = complete_ ? "scan was already complete" : "scan complete with " + std::to_string(taken_) + " views";
    complete("capture/finish called");
    return true;
  }

  void onEndOfStream(const std_msgs::EmptyConstPtr&) {
    // The driver's last frames may still be in the synchroniser queue: give them a moment.
    end_timer_ = nh_.createWallTimer(
        ros::WallDuration(0.5),
        [this](const ros::WallTimerEvent&) {
          std::lock_guard<std::mutex> lock(mutex_);
          complete("the recording ended (" + std::to_string(frames_) + " frames)");
        },
        true);
  }

  void onClock(const rosgraph_msgs::ClockConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_clock_wall_ = ros::WallTime::now();
  }

  void onTimer(const ros::WallTimerEvent&) {
    diagnostics_->update();
    if (idle_timeout_ <= 0 || !ros::Time::isSimTime()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (frames_ == 0 || complete_) return;
    if (last_clock_wall_.isZero()) {
      ROS_WARN_STREAM_THROTTLE(30.0,
                               "view_selector: /use_sim_time is set but nothing arrives on /clock: play the bag "
                               "with --clock; the scan ends at the view budget, capture/finish or 'q'");
      return;
    }
    const double silent = (ros::WallTime::now() - last_clock_wall_).toSec();
    if (silent > idle_timeout_) {
      std::ostringstream why;
      why << "/clock silent for " << silent << " s (> idle_timeout " << idle_timeout_ << " s): the bag ended";
      complete(why.str());
    }
  }

  void readKeys() {
    termios saved{};
    tcgetattr(STDIN_FILENO, &saved);
    termios raw = saved;
    raw.c_lflag &= ~(ICANON | ECHO);
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    while (!stop_keyboard_ && ros::ok()) {
      pollfd fd{STDIN_FILENO, POLLIN, 0};
      if (poll(&fd, 1, 100) <= 0) continue;
      char c = 0;
      if (read(STDIN_FILENO, &c, 1) != 1) break;
      if (c == ' ' || c == '\n' || c == '\r') {
        std::string message;
        uint32_t id = 0;
        if (!captureNow(&message, &id)) ROS_WARN_STREAM("view_selector: key press: " << message);
      } else if (c == 'q') {
        std::lock_guard<std::mutex> lock(mutex_);
        complete("'q' pressed");
      }
    }
    tcsetattr(STDIN_FILENO, TCSANOW, &saved);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (frames_ == 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no synchronised frames yet");
    } else if (skewed_ > 0 || failures_ > 0 || monitor_->missingFrames() > 0 || monitor_->unmatchedMessages() > 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "frames missing, unsynchronised or rejected, or rgb/depth stamps skewed");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, complete_ ? "scan complete" : "selecting views");
    }
    stat.add("mode", mode_);
    stat.add("synchronised frames", frames_);
    stat.add("views", taken_);
    stat.add("view budget", views_);
    stat.add("skewed pairs", skewed_);
    stat.add("rejected frames", failures_);
    stat.add("frames missing (gaps)", monitor_->missingFrames());
    stat.add("messages without partners", monitor_->unmatchedMessages());
    stat.add("last view stamp", last_view_stamp_.toSec());
    stat.add("complete", complete_);
    if (ros::Time::isSimTime())
      stat.add("wall s since /clock",
               last_clock_wall_.isZero() ? -1.0 : (ros::WallTime::now() - last_clock_wall_).toSec());
  }

  ros::NodeHandle nh_, pnh_;
  std::string camera_, mode_, depth_encoding_;
  int every_n_ = 30, views_ = 24, queue_size_ = 10;
  double interval_ = 1.0, max_interval_ = 0.02, sync_warning_ = 0.01, idle_timeout_ = 5.0;
  bool keyboard_ = true;

  message_filters::Subscriber<sensor_msgs::Image> rgb_sub_, depth_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::Synchronizer<Policy>> sync_;
  ros::Subscriber end_sub_, clock_sub_;
  ros::Publisher views_pub_, complete_pub_, taken_pub_;
  ros::ServiceServer capture_srv_, finish_srv_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  ros::WallTimer timer_, end_timer_;

  std::mutex mutex_;
  size_t frames_ = 0, taken_ = 0, skewed_ = 0, failures_ = 0;
  bool complete_ = false, retry_ = false;
  std::unique_ptr<FrameStreamMonitor> monitor_;
  WarningLimiter limiter_;
  ros::Time last_view_stamp_;
  ros::WallTime last_clock_wall_;
  sensor_msgs::ImageConstPtr latest_rgb_, latest_depth_;
  sensor_msgs::CameraInfoConstPtr latest_info_;

  std::thread keyboard_thread_;
  std::atomic<bool> stop_keyboard_{false};
};

}  // namespace

KINECT3D_STAGE(ViewSelectorNode, ViewSelectorNodelet)
