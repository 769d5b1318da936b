// superres: depth super-resolution (thesis chapter 5, kinect3d_denoise/depth_super_resolution.h) of each
// kinect3d/RGBDView on `denoised`, republished on `superres`: depth x factor with the edge-aware method
// (or a baseline), colour bicubic, mask nearest, camera_info scaled (pixel-centre convention). The clean
// depth edges E that keep depth edges from being interpolated across are extracted from the incoming
// view (DepthEdgeExtractor, default parameters). factor 1 passes views through unchanged.
// Debug topic, published only while subscribed: `superres/depth` (32FC1, the super-resolved depth).
// Every parameter of kinect3d::superResolutionParamTable is a ROS parameter of the same name
// (launch/config/superres.yaml), read once at start.
#include <atomic>
#include <chrono>
#include <mutex>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_denoise/depth_super_resolution.h"
#include "ros/conversions.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

class SuperresNode : public kinect3d::ros_stage::Stage {
 public:
  SuperresNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    kinect3d::DepthSuperResolutionParams p;
    const std::string parameters = kinect3d::ros_stage::loadMethodParams(
        pnh_, p, kinect3d::superResolutionMethodFromString, kinect3d::superResolutionParamTable, depth_encoding_);
    if (p.factor != 1 && p.factor != 2 && p.factor != 4)
      throw kinect3d::InputError("superres: parameter factor must be 1, 2 or 4 (got " + std::to_string(p.factor) + ")");
    params_ = p;

    pub_ = nh_.advertise<kinect3d::RGBDView>("superres", kinect3d::ros_conversions::kViewQueueSize);
    kinect3d::ros_stage::waitForSubscribers(pub_, 2.0);  // respawned mid-scan: see ros/stage.h
    sub_ = nh_.subscribe("denoised", kinect3d::ros_conversions::kViewQueueSize, &SuperresNode::onView, this);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>("superres/depth", 2);
    ROS_INFO_STREAM("superres: " << sub_.getTopic() << " -> " << pub_.getTopic() << " (debug " << depth_pub_.getTopic()
                                 << "); " << parameters);

    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(
        nh_, pnh_, "superres", "depth super-resolution", this, &SuperresNode::diagnose);
  }

 private:
  void onView(const kinect3d::RGBDView::ConstPtr& msg) {
    flow_.arrived(msg->view_id, sub_.getTopic());
    if (params_.factor == 1) {  // pass through, untouched
      ++views_;
      pub_.publish(msg);
      return;
    }
    kinect3d::RGBDFrame in, out;
    const auto t0 = std::chrono::steady_clock::now();
    if (!flow_.process(msg->view_id, msg->header, sub_.getTopic(), [&] {
          in = kinect3d::ros_conversions::frameFromView(*msg);
          cv::Mat edges;
          if (in.hasColor()) edges = kinect3d::superResolutionEdges(in.rgb, in.depth, kinect3d::DepthEdgeParams());
          kinect3d::DepthSuperResolution(params_).compute(in, edges, out);
        })) {
      ++errors_;
      return;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++views_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_ms_ = ms;
      last_stamp_ = msg->header.stamp;
      last_size_ = std::to_string(in.width()) + "x" + std::to_string(in.height()) + " -> " +
                   std::to_string(out.width()) + "x" + std::to_string(out.height());
    }
    pub_.publish(kinect3d::ros_conversions::viewFromFrame(out, msg->header, depth_encoding_));
    if (depth_pub_.getNumSubscribers() > 0)
      depth_pub_.publish(kinect3d::ros_conversions::imageFromDepth(out.depth, msg->header));
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (errors_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "views rejected (bad encodings or sizes)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, views_ ? "super-resolving" : "waiting for views");
    stat.add("method", kinect3d::toString(params_.method));
    stat.add("factor", params_.factor);
    stat.add("views", views_.load());
    stat.add("last ms", last_ms_);
    stat.add("last size", last_size_);
    stat.add("last stamp", last_stamp_.toSec());
    flow_.diagnose(stat);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::ros_conversions::ViewFlow flow_{nh_, "superres"};
  kinect3d::DepthSuperResolutionParams params_;
  std::string depth_encoding_;
  ros::Subscriber sub_;
  ros::Publisher pub_, depth_pub_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  std::atomic<size_t> views_{0}, errors_{0};
  std::mutex mutex_;
  double last_ms_ = 0;
  std::string last_size_;
  ros::Time last_stamp_;
};

}  // namespace

KINECT3D_STAGE(SuperresNode, SuperresNodelet)
