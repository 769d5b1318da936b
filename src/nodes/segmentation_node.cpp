// segmentation: green-screen object segmentation (thesis 3.2.1, kinect3d_capture/green_screen_segmenter.h)
// of each kinect3d/RGBDView on `views`, republished on `segmented` with the mask set and depth invalid
// outside the object. Debug topics, published only while subscribed: `segmentation/mask` (mono8) and
// `segmentation/overlay` (rgb8, background darkened) for rviz / image_view. When no background or no
// object is found the view is passed on unsegmented (on_failure: pass) or dropped (on_failure: drop),
// with a throttled warning saying which. Parameters: launch/config/segmentation.yaml.
#include <atomic>
#include <mutex>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/green_screen_segmenter.h"
#include "ros/conversions.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

class SegmentationNode : public kinect3d::ros_stage::Stage {
 public:
  SegmentationNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    kinect3d::GreenScreenSegmenter::Parameters p;
    pnh_.param("background_hue", p.background_hue, p.background_hue);
    pnh_.param("auto_hue", p.auto_hue, p.auto_hue);
    pnh_.param("auto_hue_min", p.auto_hue_min, p.auto_hue_min);
    pnh_.param("auto_hue_max", p.auto_hue_max, p.auto_hue_max);
    pnh_.param("hue_tolerance", p.hue_tolerance, p.hue_tolerance);
    pnh_.param("min_saturation", p.min_saturation, p.min_saturation);
    pnh_.param("min_chroma", p.min_chroma, p.min_chroma);
    pnh_.param("border_width", p.border_width, p.border_width);
    pnh_.param("min_border_support", p.min_border_support, p.min_border_support);
    pnh_.param("close_radius", p.close_radius, p.close_radius);
    pnh_.param("largest_component", p.largest_component, p.largest_component);
    pnh_.param("min_object_fraction", p.min_object_fraction, p.min_object_fraction);
    pnh_.param<std::string>("on_failure", on_failure_, "pass");
    pnh_.param<std::string>("depth_encoding", depth_encoding_, "32FC1");
    if (on_failure_ != "pass" && on_failure_ != "drop") {
      throw kinect3d::InputError("segmentation: on_failure must be pass or drop, got '" + on_failure_ + "'");
    }
    segmenter_.setParameters(p);

    pub_ = nh_.advertise<kinect3d::RGBDView>("segmented", kinect3d::ros_conversions::kViewQueueSize);
    kinect3d::ros_stage::waitForSubscribers(pub_, 2.0);  // respawned mid-scan: see ros/stage.h
    sub_ = nh_.subscribe("views", kinect3d::ros_conversions::kViewQueueSize, &SegmentationNode::onView, this);
    mask_pub_ = nh_.advertise<sensor_msgs::Image>("segmentation/mask", 2);
    overlay_pub_ = nh_.advertise<sensor_msgs::Image>("segmentation/overlay", 2);
    ROS_INFO_STREAM("segmentation: " << sub_.getTopic() << " -> " << pub_.getTopic() << " (debug "
                                     << mask_pub_.getTopic() << ", " << overlay_pub_.getTopic() << "); "
                                     << (p.auto_hue ? "automatic background hue" : "background hue ")
                                     << (p.auto_hue ? std::string() : std::to_string(p.background_hue))
                                     << ", hue_tolerance " << p.hue_tolerance << ", min_saturation " << p.min_saturation
                                     << ", min_chroma " << p.min_chroma << ", close_radius " << p.close_radius
                                     << ", largest_component " << p.largest_component << ", min_border_support "
                                     << p.min_border_support << ", on_failure " << on_failure_);

    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(
        nh_, pnh_, "segmentation", "green-screen segmentation", this, &SegmentationNode::diagnose);
  }

 private:
  void onView(const kinect3d::RGBDView::ConstPtr& msg) {
    kinect3d::RGBDFrame in, out;
    kinect3d::SegmentationResult result;
    flow_.arrived(msg->view_id, sub_.getTopic());
    if (!flow_.process(msg->view_id, msg->header, sub_.getTopic(), [&] {
          in = kinect3d::ros_conversions::frameFromView(*msg);
          result = segmenter_.compute(in, out);
        })) {
      ++errors_;
      return;
    }
    ++views_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_message_ = result.message;
    }
    if (!result.ok()) {
      ++failures_;
      ROS_WARN_STREAM_THROTTLE(5.0, "segmentation: view "
                                        << msg->view_id << ": " << result.message << " ("
                                        << (on_failure_ == "pass" ? "passed on unsegmented" : "dropped") << ")");
      if (on_failure_ == "drop") {
        flow_.reject(msg->view_id, msg->header, "dropped (on_failure drop): " + result.message);
        return;
      }
    }
    pub_.publish(kinect3d::ros_conversions::viewFromFrame(out, msg->header, depth_encoding_));
    if (result.ok() && mask_pub_.getNumSubscribers() > 0) {
      mask_pub_.publish(kinect3d::ros_conversions::imageFromMono(out.mask, msg->header));
    }
    if (result.ok() && overlay_pub_.getNumSubscribers() > 0) {
      cv::Mat overlay = out.rgb.clone();
      cv::Mat dimmed = out.rgb * 0.3;
      dimmed.copyTo(overlay, out.mask == 0);
      overlay_pub_.publish(kinect3d::ros_conversions::imageFromColor(overlay, msg->header));
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (errors_ > 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "views rejected (bad encodings or sizes)");
    } else if (failures_ > 0) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some views had no background or object");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, views_ ? "segmenting" : "waiting for views");
    }
    stat.add("views", views_.load());
    stat.add("not segmented", failures_.load());
    stat.add("last result", last_message_);
    flow_.diagnose(stat);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::ros_conversions::ViewFlow flow_{nh_, "segmentation"};
  kinect3d::GreenScreenSegmenter segmenter_;
  std::string on_failure_, depth_encoding_;
  ros::Subscriber sub_;
  ros::Publisher pub_, mask_pub_, overlay_pub_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  std::atomic<size_t> views_{0}, failures_{0}, errors_{0};
  std::mutex mutex_;
  std::string last_message_;
};

}  // namespace

KINECT3D_STAGE(SegmentationNode, SegmentationNodelet)
