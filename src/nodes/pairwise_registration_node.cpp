// pairwise_registration: thesis 3.2.2 on each kinect3d/RGBDView arriving on the input topic
// (`superres` by default): the view's partial cloud is registered against the combined model of the
// views so far (kinect3d_registration/incremental_registration.h) and published as a
// kinect3d/RegisteredView on `registration/views` (cloud in kinect3d_view_<k>, pose in `object`, the
// pairwise result). Registered views become frames object -> kinect3d_view_<k> on /tf_static; a
// failed view is published with result.success false and no tf, and is not merged. Lazily published:
// `registration/model_cloud` (the downsampled model, PointCloud2 in `object`) and
// `registration/view_cloud` (the registered view's cloud, PointCloud2 in kinect3d_view_<k>, for rviz). Service
// `registration/reset` starts a new scan. The final poses of global_alignment (`alignment/poses`)
// replace the kinect3d_view_<k> frames on /tf_static (this node owns them). The live camera pose
// goes on /tf at each registered view's stamp (publish_camera_tf): object -> the root of the tree
// the view's optical frame hangs in (camera_link under the driver's static tf), so that the optical
// frame keeps its one parent; object -> the optical frame itself when no one publishes it. Started
// mid-scan (respawned after a crash or a kill), the node continues the scan's object frame from the
// registered views the modeling node holds (`model/registered_views`, waited for `recover_wait` s), the
// input views of the last few it saved in `state_dir` (their SIFT features and images: the next view's
// coarse step needs them), and puts their frames back on /tf_static; the views that arrived while it
// was down are lost and reported missing downstream. View 0 always starts a new scan. Parameters:
// launch/config/pairwise_registration.yaml (the same names as `kinect3d register` options).
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/TransformStamped.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <boost/make_shared.hpp>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/RGBDView.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d/RegisteredViews.h"
#include "kinect3d/ViewPoses.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/incremental_registration.h"
#include "ros/conversions.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

class PairwiseRegistrationNode : public kinect3d::ros_stage::Stage {
 public:
  PairwiseRegistrationNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh)
      : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
    kinect3d::IncrementalRegistrationParameters p;
    std::string target, coarse, fine, metric, sensor;
    pnh_.param<std::string>("input_topic", input_topic_, "superres");
    pnh_.param("publish_camera_tf", publish_camera_tf_, true);
    pnh_.param("recover_wait", recover_wait_, 2.0);
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    const std::string default_state = (ros_home ? std::string(ros_home) : std::string(home ? home : "/tmp") + "/.ros") +
                                      "/kinect3d" + pnh_.getNamespace() + "_state";
    pnh_.param<std::string>("state_dir", state_dir_, "");
    if (state_dir_.empty()) state_dir_ = default_state;
    pnh_.param<std::string>("target", target, "model");
    pnh_.param<std::string>("coarse", coarse, "sift");
    pnh_.param<std::string>("fine", fine, "icp-sift");
    pnh_.param<std::string>("metric", metric, "point-to-plane");
    pnh_.param<std::string>("sensor", sensor, "kinect1");
    pnh_.param("fpfh_fallback", p.fpfh_fallback, p.fpfh_fallback);
    pnh_.param("voxel_size", p.cloud.voxel_size, p.cloud.voxel_size);
    pnh_.param("model_voxel_size", p.model_voxel_size, p.model_voxel_size);
    pnh_.param("sift_ratio", p.sift.ratio, p.sift.ratio);
    pnh_.param("sift_contrast_threshold", p.sift.contrast_threshold, p.sift.contrast_threshold);
    pnh_.param("sift_min_object_size_px", p.sift.min_object_size_px, p.sift.min_object_size_px);
    pnh_.param("guided_matching", p.guided_matching, p.guided_matching);
    pnh_.param("warped_matching", p.warped_matching, p.warped_matching);
    pnh_.param("ransac_inlier_sigmas", p.ransac.inlier_sigmas, p.ransac.inlier_sigmas);
    pnh_.param("min_sift_inliers", p.min_sift_inliers, p.min_sift_inliers);
    pnh_.param("max_iterations", p.icp.max_iterations, p.icp.max_iterations);
    pnh_.param("initial_feature_weight", p.icp.initial_feature_weight, p.icp.initial_feature_weight);
    pnh_.param("min_feature_weight", p.icp.min_feature_weight, p.icp.min_feature_weight);
    pnh_.param("weight_decay_iterations", p.icp.weight_decay_iterations, p.icp.weight_decay_iterations);
    pnh_.param("min_fitness", p.min_fitness, p.min_fitness);
    pnh_.param("max_rmse", p.max_rmse, p.max_rmse);
    pnh_.param("min_constraint_ratio", p.min_constraint_ratio, p.min_constraint_ratio);
    pnh_.param("max_view_rotation_deg", p.max_view_rotation_deg, p.max_view_rotation_deg);
    p.target = kinect3d::parseRegistrationTarget(target);
    p.coarse = kinect3d::parseCoarseMethod(coarse);
    p.fine = kinect3d::parseFineMethod(fine);
    p.icp_sift_metric = kinect3d::parseIcpMetric(metric);
    p.sift.noise = kinect3d::DepthNoiseModel::fromName(sensor);
    registration_ = std::make_unique<kinect3d::IncrementalRegistration>(p);
    recoverScan();

    views_pub_ =
        nh_.advertise<kinect3d::RegisteredView>("registration/views", kinect3d::ros_conversions::kViewQueueSize);
    // Respawned mid-scan: global_alignment, modeling and any checker must hear the next view, so they
    // connect before views come in.
    kinect3d::ros_stage::waitForSubscribers(views_pub_, 2.0);
    sub_ =
        nh_.subscribe(input_topic_, kinect3d::ros_conversions::kViewQueueSize, &PairwiseRegistrationNode::onView, this);
    model_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("registration/model_cloud", 1, true);
    view_cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("registration/view_cloud", 1, true);
    reset_srv_ = nh_.advertiseService("registration/reset", &PairwiseRegistrationNode::onReset, this);
    aligned_sub_ = nh_.subscribe("alignment/poses", 1, &PairwiseRegistrationNode::onAlignedPoses, this);
    ROS_INFO_STREAM("pairwise_registration: "
                    << sub_.getTopic() << " -> " << views_pub_.getTopic() << ", " << model_pub_.getTopic()
                    << ", /tf_static; target " << target << ", coarse " << coarse << ", fine " << fine << ", metric "
                    << metric << ", sensor " << sensor << ", fpfh_fallback " << p.fpfh_fallback << ", voxel_size "
                    << p.cloud.voxel_size << ", model_voxel_size " << p.model_voxel_size << ", sift_ratio "
                    << p.sift.ratio << ", sift_contrast_threshold " << p.sift.contrast_threshold
                    << ", sift_min_object_size_px " << p.sift.min_object_size_px << ", guided_matching "
                    << p.guided_matching << ", warped_matching " << p.warped_matching << ", min_sift_inliers "
                    << p.min_sift_inliers << ", max_iterations " << p.icp.max_iterations << ", feature weight "
                    << p.icp.initial_feature_weight << " -> " << p.icp.min_feature_weight << " over "
                    << p.icp.weight_decay_iterations << " it, min_fitness " << p.min_fitness << ", max_rmse "
                    << p.max_rmse << ", min_constraint_ratio " << p.min_constraint_ratio << ", publish_camera_tf "
                    << publish_camera_tf_);
    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(
        nh_, pnh_, "pairwise_registration", "pairwise registration", this, &PairwiseRegistrationNode::diagnose);
  }

 private:
  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    registration_->reset();
    res.success = true;
    res.message = "registration reset: the next view defines the object frame";
    ROS_INFO_STREAM("pairwise_registration: " << res.message);
    return true;
  }

  // Global alignment corrected the poses: the view frames on /tf_static follow (sendTransform replaces a
  // frame already sent with the same child id).
  void onAlignedPoses(const kinect3d::ViewPoses::ConstPtr& msg) {
    std::vector<geometry_msgs::TransformStamped> transforms;
    for (size_t i = 0; i < msg->view_ids.size() && i < msg->poses.size(); ++i) {
      Eigen::Isometry3d pose;
      tf2::fromMsg(msg->poses[i], pose);
      geometry_msgs::TransformStamped tf = tf2::eigenToTransform(pose);
      tf.header.stamp = msg->header.stamp;
      tf.header.frame_id = "object";
      tf.child_frame_id = "kinect3d_view_" + std::to_string(msg->view_ids[i]);
      transforms.push_back(tf);
    }
    tf_static_.sendTransform(transforms);
    ROS_INFO_STREAM("pairwise_registration: " << transforms.size() << " view frames on /tf_static updated from "
                                              << aligned_sub_.getTopic());
  }

  /// The scan so far from the modeling node, when this process starts in the middle of one.
  void recoverScan() {
    ros::ServiceClient client = nh_.serviceClient<kinect3d::RegisteredViews>("model/registered_views");
    kinect3d::RegisteredViews srv;
    if (recover_wait_ <= 0.0 || !client.waitForExistence(ros::Duration(recover_wait_)) || !client.call(srv)) return;
    if (srv.response.final || srv.response.views.empty()) return;  // no scan in progress
    std::vector<geometry_msgs::TransformStamped> frames;
    size_t with_frames = 0;
    for (const kinect3d::RegisteredView& msg : srv.response.views) {
      kinect3d::RegisteredViewResult view;
      view.view_id = msg.view_id;
      view.stamp = msg.header.stamp.toSec();
      view.cloud = pcl::make_shared<kinect3d::ViewCloud>();
      pcl::fromROSMsg(msg.cloud, *view.cloud);
      Eigen::Isometry3d pose;
      tf2::fromMsg(msg.pose, pose);
      view.pose = pose.matrix();
      std::optional<kinect3d::RGBDFrame> frame;
      if (kinect3d::RGBDView::Ptr saved = loadState(msg.view_id)) {
        try {
          frame = kinect3d::ros_conversions::frameFromView(*saved);
          ++with_frames;
        } catch (const kinect3d::InputError& e) {
          ROS_WARN_STREAM("pairwise_registration: saved view " << msg.view_id << " unusable: " << e.what());
        }
      }
      try {
        registration_->restoreView(view, frame ? &*frame : nullptr);
      } catch (const kinect3d::InputError& e) {
        ROS_ERROR_STREAM("pairwise_registration: " << e.what() << "; the scan so far is not recovered");
        registration_->reset();
        return;
      }
      geometry_msgs::TransformStamped tf = tf2::eigenToTransform(pose);
      tf.header.stamp = msg.header.stamp;
      tf.header.frame_id = "object";
      tf.child_frame_id = "kinect3d_view_" + std::to_string(msg.view_id);
      frames.push_back(tf);
    }
    tf_static_.sendTransform(frames);
    recovered_ = frames.size();
    ROS_WARN_STREAM("pairwise_registration: started in the middle of a scan: recovered "
                    << recovered_ << " registered views (" << srv.response.views.front().view_id << " .. "
                    << registration_->lastViewId() << ") from " << client.getService() << ", " << with_frames
                    << " with their saved input view (SIFT references) from " << state_dir_
                    << "; the next views continue their object frame");
  }

  void onView(const kinect3d::RGBDView::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->view_id == 0) {
      if (registration_->mergedViews() > 0) ROS_INFO("pairwise_registration: view 0 again: a new scan starts");
      registration_->reset();
      clearState();
    } else if (registration_->mergedViews() > 0 && msg->view_id <= registration_->lastViewId()) {
      ROS_WARN_STREAM("pairwise_registration: view " << msg->view_id << " on " << sub_.getTopic()
                                                     << " is not after the last registered view "
                                                     << registration_->lastViewId() << "; ignored");
      return;
    }
    kinect3d::RegisteredViewResult view;
    flow_.arrived(msg->view_id, sub_.getTopic());
    if (!flow_.process(msg->view_id, msg->header, sub_.getTopic(),
                       [&] { registration_->addView(kinect3d::ros_conversions::frameFromView(*msg), view); })) {
      ++errors_;
      return;
    }
    const kinect3d::PairwiseResult& r = view.result;
    ++views_;
    if (!r.success) {
      ++failed_;
      ROS_WARN_STREAM_THROTTLE(1.0, "pairwise_registration: " << r.status << " (view kept, not merged)");
    }
    last_status_ = r.status;
    last_ms_ = r.milliseconds;
    last_fitness_ = r.fitness;
    last_stamp_ = msg->header.stamp;

    const std::string view_frame = "kinect3d_view_" + std::to_string(msg->view_id);
    kinect3d::RegisteredView out;
    out.header.stamp = msg->header.stamp;
    out.header.frame_id = "object";
    out.view_id = msg->view_id;
    pcl::toROSMsg(*view.cloud, out.cloud);
    out.cloud.header.stamp = msg->header.stamp;
    out.cloud.header.frame_id = view_frame;
    out.pose = tf2::toMsg(Eigen::Isometry3d(view.pose));
    auto& pr = out.result;
    pr.source_view = r.source_view;
    pr.target_view = r.target_view;
    pr.target_is_model = r.target_is_model;
    pr.transform = tf2::eigenToTransform(Eigen::Isometry3d(r.transform)).transform;
    pr.sift_matches = r.sift_matches;
    pr.ransac_inliers = r.ransac_inliers;
    pr.coarse_method = r.coarse_method;
    pr.icp_iterations = r.icp_iterations;
    pr.fitness = static_cast<float>(r.fitness);
    pr.rmse = static_cast<float>(r.rmse);
    pr.converged = r.converged;
    pr.success = r.success;
    pr.status = r.status;
    pr.milliseconds = static_cast<float>(r.milliseconds);
    views_pub_.publish(out);

    if (r.success) {
      saveState(*msg);
      geometry_msgs::TransformStamped tf = tf2::eigenToTransform(Eigen::Isometry3d(view.pose));
      tf.header.stamp = msg->header.stamp;
      tf.header.frame_id = "object";
      tf.child_frame_id = view_frame;
      tf_static_.sendTransform(tf);  // accumulates: every registered view stays on /tf_static
      if (publish_camera_tf_) publishCameraPose(msg->header, view.pose);
      if (view_cloud_pub_.getNumSubscribers() > 0) view_cloud_pub_.publish(out.cloud);
      if (model_pub_.getNumSubscribers() > 0) {
        sensor_msgs::PointCloud2 model;
        pcl::toROSMsg(registration_->model(), model);
        model.header.stamp = msg->header.stamp;
        model.header.frame_id = "object";
        model_pub_.publish(model);
      }
    }
  }

  // The input views of the last merged views, on disk, so that a respawned node has their SIFT references.
  std::string statePath(uint32_t view_id) const { return state_dir_ + "/view_" + std::to_string(view_id) + ".msg"; }

  void clearState() {
    std::error_code ec;
    std::filesystem::remove_all(state_dir_, ec);
  }

  void saveState(const kinect3d::RGBDView& msg) {
    std::error_code ec;
    std::filesystem::create_directories(state_dir_, ec);
    const uint32_t size = ros::serialization::serializationLength(msg);
    std::vector<uint8_t> buffer(size);
    ros::serialization::OStream stream(buffer.data(), size);
    ros::serialization::serialize(stream, msg);
    std::ofstream out(statePath(msg.view_id), std::ios::binary);
    out.write(reinterpret_cast<const char*>(buffer.data()), size);
    if (!out) {
      ROS_WARN_STREAM_ONCE("pairwise_registration: cannot save view " << msg.view_id << " in " << state_dir_
                                                                      << ": a respawn will lack its SIFT references");
      return;
    }
    saved_.push_back(msg.view_id);
    const size_t keep = static_cast<size_t>(std::max(1, registration_->parameters().sift_reference_views));
    while (saved_.size() > keep) {
      std::filesystem::remove(statePath(saved_.front()), ec);
      saved_.erase(saved_.begin());
    }
  }

  kinect3d::RGBDView::Ptr loadState(uint32_t view_id) const {
    std::ifstream in(statePath(view_id), std::ios::binary);
    if (!in) return nullptr;
    std::vector<uint8_t> buffer((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto msg = boost::make_shared<kinect3d::RGBDView>();
    try {
      ros::serialization::IStream stream(buffer.data(), static_cast<uint32_t>(buffer.size()));
      ros::serialization::deserialize(stream, *msg);
    } catch (const std::exception& e) {
      ROS_WARN_STREAM("pairwise_registration: " << statePath(view_id) << " unreadable: " << e.what());
      return nullptr;
    }
    return msg;
  }

  /// DESIGN 2: the live camera pose object -> camera on /tf at the view's stamp. tf allows one parent
  /// per frame and the driver's static tf already parents the optical frame (camera_link -> ... ->
  /// optical), so the pose is attached above the root of that tree: T_object_root = T_object_optical
  /// T_optical_root. Without a tree (a bag without /tf_static) the optical frame itself is the root.
  void publishCameraPose(const std_msgs::Header& header, const Eigen::Matrix4d& pose) {
    const std::string& optical = header.frame_id;
    if (optical.empty()) return;
    if (optical == "object") return;
    // Up the tree to its root, stopping below `object` (our own earlier poses hang the root there).
    std::string root = optical, parent;
    for (int depth = 0;
         depth < 32 && tf_buffer_._getParent(root, ros::Time(0), parent) && parent != root && parent != "object";
         ++depth)
      root = parent;
    Eigen::Isometry3d object_to_root(pose);
    if (root != optical) {
      try {
        object_to_root =
            object_to_root * tf2::transformToEigen(tf_buffer_.lookupTransform(optical, root, ros::Time(0)));
      } catch (const tf2::TransformException& e) {
        ROS_WARN_STREAM_THROTTLE(
            10.0, "pairwise_registration: no camera pose on /tf: " << optical << " -> " << root << ": " << e.what());
        return;
      }
    }
    if (root != camera_tf_child_) {
      ROS_INFO_STREAM("pairwise_registration: live camera pose on /tf as object -> " << root);
      camera_tf_child_ = root;
    }
    geometry_msgs::TransformStamped tf = tf2::eigenToTransform(object_to_root);
    tf.header.stamp = header.stamp;
    tf.header.frame_id = "object";
    tf.child_frame_id = root;
    tf_.sendTransform(tf);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (errors_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "views rejected (bad encodings or sizes)");
    else if (failed_ > 0)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some views could not be registered");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, views_ ? "registering" : "waiting for views");
    stat.add("views", views_.load());
    stat.add("merged", registration_->mergedViews());
    stat.add("recovered at start", recovered_);
    stat.add("failed", failed_.load());
    stat.add("model points", registration_->model().size());
    stat.add("last status", last_status_);
    stat.add("last ms", last_ms_);
    stat.add("last fitness", last_fitness_);
    stat.add("last stamp", last_stamp_.toSec());
    flow_.diagnose(stat);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::ros_conversions::ViewFlow flow_{nh_, "pairwise_registration"};
  std::string input_topic_;
  std::unique_ptr<kinect3d::IncrementalRegistration> registration_;
  ros::Subscriber sub_, aligned_sub_;
  ros::Publisher views_pub_, model_pub_, view_cloud_pub_;
  ros::ServiceServer reset_srv_;
  tf2_ros::StaticTransformBroadcaster tf_static_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  bool publish_camera_tf_ = true;
  double recover_wait_ = 2.0;
  std::string state_dir_;
  std::vector<uint32_t> saved_;  ///< view ids whose input view is in state_dir_, oldest first
  size_t recovered_ = 0;
  std::string camera_tf_child_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  std::atomic<size_t> views_{0}, failed_{0}, errors_{0};
  std::mutex mutex_;
  std::string last_status_;
  double last_ms_ = 0, last_fitness_ = 0;
  ros::Time last_stamp_;
};

}  // namespace

KINECT3D_STAGE(PairwiseRegistrationNode, PairwiseRegistrationNodelet)
