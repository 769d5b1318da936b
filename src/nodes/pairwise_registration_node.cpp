// pairwise_registration: thesis 3.2.2 on each kinect3d/RGBDView arriving on the input topic
// (`superres` by default): the view's partial cloud is registered against the combined model of the
// views so far (kinect3d_registration/incremental_registration.h) and published as a
// kinect3d/RegisteredView on `registration/views` (cloud in kinect3d_view_<k>, pose in `object`, the
// pairwise result). Registered views become frames object -> kinect3d_view_<k> on /tf_static; a
// failed view is published with result.success false and no tf, and is not merged. Lazily published:
// `registration/model_cloud` (the downsampled model, PointCloud2 in `object`). Service
// `registration/reset` starts a new scan. The final poses of global_alignment (`alignment/poses`)
// replace the kinect3d_view_<k> frames on /tf_static (this node owns them). The live camera pose
// goes on /tf at each registered view's stamp (publish_camera_tf): object -> the root of the tree
// the view's optical frame hangs in (camera_link under the driver's static tf), so that the optical
// frame keeps its one parent; object -> the optical frame itself when no one publishes it. Parameters:
// launch/config/pairwise_registration.yaml (the same names as `kinect3d register` options).
#include <atomic>
#include <mutex>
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

#include "kinect3d/RGBDView.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d/ViewPoses.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/incremental_registration.h"
#include "ros/conversions.h"
#include "ros/view_guard.h"

namespace {

class PairwiseRegistrationNode {
 public:
  PairwiseRegistrationNode() : pnh_("~"), tf_listener_(tf_buffer_) {
    kinect3d::IncrementalRegistrationParameters p;
    std::string target, coarse, fine, metric, sensor;
    pnh_.param<std::string>("input_topic", input_topic_, "superres");
    pnh_.param("publish_camera_tf", publish_camera_tf_, true);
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

    sub_ = nh_.subscribe(input_topic_, 5, &PairwiseRegistrationNode::onView, this);
    views_pub_ = nh_.advertise<kinect3d::RegisteredView>("registration/views", 20);
    model_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("registration/model_cloud", 1, true);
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
    updater_.setHardwareID("pairwise_registration");
    updater_.add("pairwise registration", this, &PairwiseRegistrationNode::diagnose);
    timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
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

  void onView(const kinect3d::RGBDView::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    kinect3d::RegisteredViewResult view;
    if (!kinect3d::ros_conversions::guardView("pairwise_registration", msg->view_id, sub_.getTopic(), [&] {
          registration_->addView(kinect3d::ros_conversions::frameFromView(*msg), view);
        })) {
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
      geometry_msgs::TransformStamped tf = tf2::eigenToTransform(Eigen::Isometry3d(view.pose));
      tf.header.stamp = msg->header.stamp;
      tf.header.frame_id = "object";
      tf.child_frame_id = view_frame;
      tf_static_.sendTransform(tf);  // accumulates: every registered view stays on /tf_static
      if (publish_camera_tf_) publishCameraPose(msg->header, view.pose);
      if (model_pub_.getNumSubscribers() > 0) {
        sensor_msgs::PointCloud2 model;
        pcl::toROSMsg(registration_->model(), model);
        model.header.stamp = msg->header.stamp;
        model.header.frame_id = "object";
        model_pub_.publish(model);
      }
    }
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
    stat.add("failed", failed_.load());
    stat.add("rejected", errors_.load());
    stat.add("model points", registration_->model().size());
    stat.add("last status", last_status_);
    stat.add("last ms", last_ms_);
    stat.add("last fitness", last_fitness_);
    stat.add("last stamp", last_stamp_.toSec());
  }

  ros::NodeHandle nh_, pnh_;
  std::string input_topic_;
  std::unique_ptr<kinect3d::IncrementalRegistration> registration_;
  ros::Subscriber sub_, aligned_sub_;
  ros::Publisher views_pub_, model_pub_;
  ros::ServiceServer reset_srv_;
  tf2_ros::StaticTransformBroadcaster tf_static_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  bool publish_camera_tf_ = true;
  std::string camera_tf_child_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
  std::atomic<size_t> views_{0}, failed_{0}, errors_{0};
  std::mutex mutex_;
  std::string last_status_;
  double last_ms_ = 0, last_fitness_ = 0;
  ros::Time last_stamp_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "pairwise_registration");
  try {
    PairwiseRegistrationNode node;
    ros::spin();
  } catch (const kinect3d::InputError& e) {
    ROS_FATAL_STREAM(e.what());
    return 1;
  }
  return 0;
}
