// denoise: depth hole filling and denoising (thesis chapter 4, kinect3d_denoise/depth_denoiser.h) of
// each kinect3d/RGBDView on `segmented`, republished on `denoised` (the mask, when set, restricts the
// filling to the object and the published depth is masked). Method `none` passes views through.
// Debug topics, published only while subscribed: `denoise/depth` (32FC1, the filled depth) and
// `denoise/edges` (mono8, the clean depth edge image E). Every parameter of
// kinect3d::denoiseParamTable is a ROS parameter of the same name (launch/config/denoise.yaml) and
// is dynamic_reconfigure-able (cfg/Denoise.cfg).
#include <atomic>
#include <chrono>
#include <mutex>

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <boost/any.hpp>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/DenoiseConfig.h"
#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_denoise/depth_denoiser.h"
#include "ros/conversions.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

class DenoiseNode : public kinect3d::ros_stage::Stage {
 public:
  DenoiseNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    kinect3d::DepthDenoiserParams p;
    const std::string parameters = kinect3d::ros_stage::loadMethodParams(pnh_, p, kinect3d::denoiseMethodFromString,
                                                                         kinect3d::denoiseParamTable, depth_encoding_);
    params_ = p;

    pub_ = nh_.advertise<kinect3d::RGBDView>("denoised", kinect3d::ros_conversions::kViewQueueSize);
    kinect3d::ros_stage::waitForSubscribers(pub_, 2.0);  // respawned mid-scan: see ros/stage.h
    sub_ = nh_.subscribe("segmented", kinect3d::ros_conversions::kViewQueueSize, &DenoiseNode::onView, this);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>("denoise/depth", 2);
    edges_pub_ = nh_.advertise<sensor_msgs::Image>("denoise/edges", 2);
    ROS_INFO_STREAM("denoise: " << sub_.getTopic() << " -> " << pub_.getTopic() << " (debug " << depth_pub_.getTopic()
                                << ", " << edges_pub_.getTopic() << "); " << parameters);

    reconfigure_.setCallback([this](kinect3d::DenoiseConfig& config, uint32_t) { onReconfigure(config); });
    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(nh_, pnh_, "denoise", "depth denoising",
                                                                           this, &DenoiseNode::diagnose);
  }

 private:
  // Copies every field of the reconfigured config into the parameter struct by name, so the
  // .cfg, the ROS parameters and denoiseParamTable cannot drift apart silently: an unknown name is
  // reported once.
  void onReconfigure(const kinect3d::DenoiseConfig& config) {
    std::lock_guard<std::mutex> lock(mutex_);
    kinect3d::DepthDenoiserParams p = params_;
    const auto table = kinect3d::denoiseParamTable(p);
    for (const auto& description : kinect3d::DenoiseConfig::__getParamDescriptions__()) {
      boost::any value;
      description->getValue(config, value);
      if (description->name == "method") {
        try {
          p.method = kinect3d::denoiseMethodFromString(boost::any_cast<std::string>(value));
        } catch (const kinect3d::InputError& e) {
          ROS_ERROR_STREAM("denoise: reconfigure: " << e.what());
        }
        continue;
      }
      bool found = false;
      for (const kinect3d::DenoiseParamRef& ref : table) {
        if (ref.name != description->name) continue;
        found = true;
        if (auto* d = std::get_if<double*>(&ref.value)) **d = boost::any_cast<double>(value);
        if (auto* i = std::get_if<int*>(&ref.value)) **i = boost::any_cast<int>(value);
        if (auto* b = std::get_if<bool*>(&ref.value)) **b = boost::any_cast<bool>(value);
      }
      if (!found) ROS_WARN_STREAM_ONCE("denoise: reconfigure parameter '" << description->name << "' is not used");
    }
    params_ = p;
    ROS_INFO_STREAM("denoise: reconfigured, method " << kinect3d::toString(p.method));
  }

  void onView(const kinect3d::RGBDView::ConstPtr& msg) {
    kinect3d::DepthDenoiserParams params;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      params = params_;
    }
    kinect3d::RGBDFrame in, out;
    cv::Mat edges;
    const bool want_edges = edges_pub_.getNumSubscribers() > 0;
    const auto t0 = std::chrono::steady_clock::now();
    flow_.arrived(msg->view_id, sub_.getTopic());
    if (!flow_.process(msg->view_id, msg->header, sub_.getTopic(), [&] {
          in = kinect3d::ros_conversions::frameFromView(*msg);
          denoiser_.setParams(params);  // one denoiser for the stream: its buffers are kept across views
          denoiser_.compute(in, out, want_edges ? &edges : nullptr);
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
      holes_in_ = kinect3d::holeFraction(in.depth);
      holes_out_ = kinect3d::holeFraction(out.depth);
    }
    pub_.publish(kinect3d::ros_conversions::viewFromFrame(out, msg->header, depth_encoding_));
    if (depth_pub_.getNumSubscribers() > 0)
      depth_pub_.publish(kinect3d::ros_conversions::imageFromDepth(out.depth, msg->header));
    if (want_edges && !edges.empty()) edges_pub_.publish(kinect3d::ros_conversions::imageFromMono(edges, msg->header));
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (errors_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "views rejected (bad encodings or sizes)");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, views_ ? "denoising" : "waiting for views");
    stat.add("method", kinect3d::toString(params_.method));
    stat.add("views", views_.load());
    stat.add("last ms", last_ms_);
    stat.add("last stamp", last_stamp_.toSec());
    stat.add("hole fraction in", holes_in_);
    stat.add("hole fraction out", holes_out_);
    flow_.diagnose(stat);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::ros_conversions::ViewFlow flow_{nh_, "denoise"};
  kinect3d::DepthDenoiserParams params_;
  kinect3d::DepthDenoiser denoiser_;  ///< used by onView only (one callback thread)
  std::string depth_encoding_;
  ros::Subscriber sub_;
  ros::Publisher pub_, depth_pub_, edges_pub_;
  dynamic_reconfigure::Server<kinect3d::DenoiseConfig> reconfigure_{pnh_};
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  std::atomic<size_t> views_{0}, errors_{0};
  std::mutex mutex_;
  double last_ms_ = 0, holes_in_ = 0, holes_out_ = 0;
  ros::Time last_stamp_;
};

}  // namespace

KINECT3D_STAGE(DenoiseNode, DenoiseNodelet)
