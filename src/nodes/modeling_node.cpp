// modeling: thesis 3.3 in the node graph. Collects the registered views of `registration/views`
// and, while they arrive, publishes their fused cloud on `model/cloud` (PointCloud2 in `object`,
// voxel `progress_voxel`) so rviz shows the model growing. When the final poses of global alignment
// arrive on `alignment/poses` (build_on_final), or on the `model/build` service (kinect3d/BuildModel),
// it builds the model (kinect3d_modeling/model_builder.h: fusion, outlier removal, MLS eq. 3.5,
// greedy-projection mesh with vertex colours), writes it to `output_dir` (model.ply, model_cloud.ply
// and poses.txt, DESIGN.md section 4) and publishes `model/cloud`, `model/mesh` (Marker
// TRIANGLE_LIST with vertex colours) and `model/status` (kinect3d/ModelStatus, latched). On shutdown,
// views received since the last build are built and written, so nothing captured is lost.
// model/status and /diagnostics account for every view taken (`scan/taken`): in the model, not
// registered, rejected by a stage (`scan/rejected`) or missing (lost between stages); a model missing
// views is "incomplete", never "done" as if it were the scan. Parameters: launch/config/modeling.yaml.
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include <diagnostic_updater/diagnostic_updater.h>
#include <pcl/common/transforms.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt32.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/Marker.h>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/BuildModel.h"
#include "kinect3d/ModelStatus.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d/RegisteredViews.h"
#include "kinect3d/ViewPoses.h"
#include "kinect3d/ViewRejected.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/trajectory.h"
#include "kinect3d_modeling/model_builder.h"
#include "kinect3d_modeling/model_writer.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace fs = std::filesystem;

namespace {

class ModelingNode : public kinect3d::ros_stage::Stage {
 public:
  ModelingNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    kinect3d::ModelBuilderParameters& p = builder_parameters_;
    pnh_.param<std::string>(
        "output_dir", output_dir_,
        (fs::path(std::getenv("HOME") ? std::getenv("HOME") : "/tmp") / ".ros" / "kinect3d").string());
    pnh_.param("formats", formats_, std::vector<std::string>{"ply", "cloud_ply"});
    pnh_.param("build_on_final", build_on_final_, true);
    pnh_.param("save_on_shutdown", save_on_shutdown_, true);
    pnh_.param("progress_voxel", progress_voxel_, 0.003);
    pnh_.param("marker_max_triangles", marker_max_triangles_, 300000);
    double d;
    pnh_.param("fusion_voxel", d, static_cast<double>(p.fusion_voxel)), p.fusion_voxel = static_cast<float>(d);
    pnh_.param("mls_radius", d, static_cast<double>(p.mls_radius)), p.mls_radius = static_cast<float>(d);
    pnh_.param("mls_polynomial_order", p.mls_polynomial_order, p.mls_polynomial_order);
    pnh_.param("mesh_max_edge", d, static_cast<double>(p.mesh_max_edge)), p.mesh_max_edge = static_cast<float>(d);
    pnh_.param("mesh_mu", p.mesh_mu, p.mesh_mu);
    pnh_.param("outlier_neighbours", p.outlier_neighbours, p.outlier_neighbours);
    pnh_.param("outlier_stddev", p.outlier_stddev, p.outlier_stddev);
    std::string sensor, mesher;
    pnh_.param<std::string>("sensor", sensor, "kinect1");
    pnh_.param<std::string>("mesher", mesher, "gp3");
    p.sampling.noise = kinect3d::DepthNoiseModel::fromName(sensor);
    p.mesher = kinect3d::parseMesherMethod(mesher);
    if (p.mesher == kinect3d::MesherMethod::kTsdf)
      throw kinect3d::InputError("modeling: mesher tsdf needs the views' depth images; use gp3 or poisson");
    for (const std::string& f : formats_) {
      if (std::find(kinect3d::modelFormats().begin(), kinect3d::modelFormats().end(), f) ==
          kinect3d::modelFormats().end())
        throw kinect3d::InputError("modeling: format '" + f + "' is not one of ply, obj, pcd, cloud_ply");
    }
    if (p.fusion_voxel < 0.f) throw kinect3d::InputError("modeling: fusion_voxel must be >= 0 (0 = automatic)");

    views_sub_ =
        nh_.subscribe("registration/views", kinect3d::ros_conversions::kViewQueueSize, &ModelingNode::onView, this);
    taken_sub_ = nh_.subscribe("scan/taken", 1, &ModelingNode::onTaken, this);
    rejected_sub_ = nh_.subscribe("scan/rejected", 100, &ModelingNode::onRejected, this);
    poses_sub_ = nh_.subscribe("alignment/poses", 1, &ModelingNode::onPoses, this);
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("model/cloud", 1, true);
    mesh_pub_ = nh_.advertise<visualization_msgs::Marker>("model/mesh", 1, true);
    status_pub_ = nh_.advertise<kinect3d::ModelStatus>("model/status", 1, true);
    build_srv_ = nh_.advertiseService("model/build", &ModelingNode::onBuild, this);
    views_srv_ = nh_.advertiseService("model/registered_views", &ModelingNode::onRegisteredViews, this);
    std::string formats;
    for (const auto& f : formats_) formats += (formats.empty() ? "" : ",") + f;
    ROS_INFO_STREAM(
        "modeling: " << views_sub_.getTopic() << " + " << poses_sub_.getTopic() << " -> " << cloud_pub_.getTopic()
                     << ", " << mesh_pub_.getTopic() << ", " << status_pub_.getTopic() << "; output_dir " << output_dir_
                     << ", formats " << formats << ", build_on_final " << build_on_final_ << ", save_on_shutdown "
                     << save_on_shutdown_ << ", progress_voxel " << progress_voxel_ << ", fusion_voxel "
                     << p.fusion_voxel << ", mls_radius " << p.mls_radius << ", mls_polynomial_order "
                     << p.mls_polynomial_order << ", mesh_max_edge " << p.mesh_max_edge << ", mesh_mu " << p.mesh_mu
                     << ", outlier_neighbours " << p.outlier_neighbours << ", outlier_stddev " << p.outlier_stddev);
    publishStatus("waiting", "waiting for registered views");
    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(nh_, pnh_, "modeling", "model building",
                                                                           this, &ModelingNode::diagnose);
  }

  /// Called after ros::spin() returns: builds and writes what arrived since the last build.
  void finish() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!save_on_shutdown_ || !changed_ || views_.empty()) return;
    ROS_INFO_STREAM("modeling: shutting down with " << views_.size() << " views not yet built; building and writing");
    std::string message;
    build(output_dir_, formats_, /*publish=*/false, message);
  }

 private:
  struct View {
    kinect3d::ViewCloud::Ptr cloud;  ///< In the view frame.
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    double stamp = 0.0;
  };

  void onTaken(const std_msgs::UInt32::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    taken_ = msg->data;
  }

  void onRejected(const kinect3d::ViewRejected::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    rejected_.insert(msg->view_id);
  }

  void onView(const kinect3d::RegisteredView::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (msg->view_id == 0 && final_) {
      ROS_INFO("modeling: view 0 again: a new scan starts");
      views_.clear();
      unregistered_.clear();
      rejected_.clear();
      final_ = false;
    }
    View v;
    v.cloud.reset(new kinect3d::ViewCloud);
    try {
      pcl::fromROSMsg(msg->cloud, *v.cloud);
    } catch (const std::exception& e) {
      ROS_ERROR_STREAM("modeling: view " << msg->view_id << ": cloud unreadable (" << e.what() << "); view skipped");
      return;
    }
    Eigen::Isometry3d pose;
    tf2::fromMsg(msg->pose, pose);
    v.pose = pose.matrix();
    v.stamp = msg->header.stamp.toSec();
    if (!msg->result.success) {
      // Kept by registration, not merged: not part of the model unless global alignment's second chance
      // (or a known turntable step) gives it a pose in the final poses.
      unregistered_[msg->view_id] = v;
      return;
    }
    views_[msg->view_id] = v;
    changed_ = true;
    last_stamp_ = msg->header.stamp;
    if (cloud_pub_.getNumSubscribers() > 0) publishProgress();
    publishStatus("fusing", std::to_string(views_.size()) + " views received");
  }

  void onPoses(const kinect3d::ViewPoses::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    size_t updated = 0;
    for (size_t i = 0; i < msg->view_ids.size() && i < msg->poses.size(); ++i) {
      auto it = views_.find(msg->view_ids[i]);
      if (it == views_.end()) {
        auto pending = unregistered_.find(msg->view_ids[i]);
        if (pending == unregistered_.end()) continue;
        it = views_.emplace(pending->first, pending->second).first;  // recovered by global alignment
        unregistered_.erase(pending);
      }
      Eigen::Isometry3d pose;
      tf2::fromMsg(msg->poses[i], pose);
      it->second.pose = pose.matrix();
      ++updated;
    }
    changed_ = changed_ || updated > 0;
    ROS_INFO_STREAM("modeling: " << updated << " poses from " << poses_sub_.getTopic()
                                 << (msg->final ? " (final)" : ""));
    if (msg->final) final_ = true;
    if (msg->final && build_on_final_) {
      std::string message;
      build(output_dir_, formats_, true, message);
    }
  }

  // The scan so far, for a respawned pairwise_registration (kinect3d/RegisteredViews).
  bool onRegisteredViews(kinect3d::RegisteredViews::Request&, kinect3d::RegisteredViews::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, v] : views_) {
      kinect3d::RegisteredView out;
      out.header.stamp = ros::Time(v.stamp);
      out.header.frame_id = "object";
      out.view_id = id;
      pcl::toROSMsg(*v.cloud, out.cloud);
      out.cloud.header.stamp = out.header.stamp;
      out.cloud.header.frame_id = "kinect3d_view_" + std::to_string(id);
      out.pose = tf2::toMsg(Eigen::Isometry3d(v.pose));
      out.result.source_view = id;
      out.result.success = true;
      out.result.status = "held by modeling";
      res.views.push_back(out);
    }
    res.final = final_;
    return true;
  }

  bool onBuild(kinect3d::BuildModel::Request& req, kinect3d::BuildModel::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<std::string> formats = req.formats.empty() ? formats_ : req.formats;
    res.success = build(req.output_dir.empty() ? output_dir_ : req.output_dir, formats, true, res.message);
    res.paths = status_.output_paths;
    res.status = status_;
    return true;
  }

  // Fuses, smooths, meshes and writes; mutex_ held. False (and `message` says why) when it could not.
  bool build(const std::string& dir, const std::vector<std::string>& formats, bool publish, std::string& message) {
    std::vector<kinect3d::ModelViewInput> inputs;
    std::vector<kinect3d::StampedPose> poses;
    for (const auto& [id, v] : views_) {
      inputs.push_back({v.cloud, v.pose});
      kinect3d::StampedPose p;
      p.stamp = v.stamp;
      p.pose = Eigen::Isometry3d(v.pose);
      poses.push_back(p);
    }
    if (inputs.empty()) {
      message = "no registered views to build a model from";
      if (publish) publishStatus("failed", message);
      ROS_WARN_STREAM("modeling: " << message);
      return false;
    }
    if (publish) publishStatus("meshing", "building from " + std::to_string(inputs.size()) + " views");
    const auto t0 = std::chrono::steady_clock::now();
    kinect3d::BuiltModel model;
    try {
      kinect3d::ModelBuilder(builder_parameters_).compute(inputs, model);
      const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const auto t1 = std::chrono::steady_clock::now();
      std::vector<std::string> paths = kinect3d::writeModel(model, dir, formats);
      const std::string poses_path = fs::absolute(fs::path(dir) / "poses.txt").string();
      kinect3d::writeTumTrajectory(poses_path, poses, "kinect3d modeling node: view -> object");
      paths.push_back(poses_path);
      const double save_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
      changed_ = false;
      status_.stage_names = {"build", "saving"};
      status_.stage_milliseconds = {static_cast<float>(build_ms), static_cast<float>(save_ms)};
      status_.output_paths = paths;
      status_.views = inputs.size();
      status_.points = model.smoothed->size();
      status_.triangles = model.triangles();
      message = "ok";
      ROS_INFO_STREAM("modeling: " << inputs.size() << " views -> " << model.smoothed->size() << " points, "
                                   << model.triangles() << " triangles in " << build_ms << " ms; wrote " << paths.size()
                                   << " files to " << dir);
    } catch (const std::exception& e) {  // InputError (nothing to fuse, unwritable folder) or a library failure
      message = e.what();
      ROS_ERROR_STREAM("modeling: model not built: " << message);
      if (publish) publishStatus("failed", message);
      return false;
    }
    const bool complete = account(message);
    if (publish) {
      publishModel(model);
      publishStatus(complete ? "done" : "incomplete", message);
    }
    return true;
  }

  /// Fills the account of the views taken into status_ and `message`; false when views are missing. mutex_ held.
  bool account(std::string& message) {
    status_.views_taken = std::max<uint32_t>(taken_, views_.empty() ? 0 : views_.rbegin()->first + 1);
    status_.unregistered_views.clear(), status_.rejected_views.clear(), status_.missing_views.clear();
    const auto list = [](const std::vector<uint32_t>& ids) {
      std::string s;
      for (uint32_t id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
      return s;
    };
    for (uint32_t id = 0; id < status_.views_taken; ++id) {
      if (views_.count(id)) continue;
      if (unregistered_.count(id))
        status_.unregistered_views.push_back(id);
      else if (rejected_.count(id))
        status_.rejected_views.push_back(id);
      else
        status_.missing_views.push_back(id);
    }
    message =
        "model of " + std::to_string(views_.size()) + " of the " + std::to_string(status_.views_taken) + " views taken";
    if (!status_.unregistered_views.empty()) message += "; not registered: " + list(status_.unregistered_views);
    if (!status_.rejected_views.empty()) message += "; rejected by a stage: " + list(status_.rejected_views);
    if (!status_.missing_views.empty()) message += "; missing (lost between stages): " + list(status_.missing_views);
    if (!status_.missing_views.empty() || 2 * views_.size() < status_.views_taken)
      ROS_WARN_STREAM("modeling: " << message);
    return status_.missing_views.empty();
  }

  void publishProgress() {
    kinect3d::ViewCloud all, sampled;
    for (const auto& [id, v] : views_) {
      kinect3d::ViewCloud moved;
      pcl::transformPointCloudWithNormals(*v.cloud, moved, Eigen::Matrix4f(v.pose.cast<float>()));
      all += moved;
    }
    kinect3d::voxelDownsample(all, static_cast<float>(progress_voxel_), sampled);
    sensor_msgs::PointCloud2 msg;
    pcl::toROSMsg(sampled, msg);
    msg.header.stamp = last_stamp_;
    msg.header.frame_id = "object";
    cloud_pub_.publish(msg);
  }

  void publishModel(const kinect3d::BuiltModel& model) {
    sensor_msgs::PointCloud2 cloud;
    pcl::toROSMsg(*model.smoothed, cloud);
    cloud.header.stamp = last_stamp_;
    cloud.header.frame_id = "object";
    cloud_pub_.publish(cloud);

    kinect3d::ViewCloud vertices;
    pcl::fromPCLPointCloud2(model.mesh.cloud, vertices);
    visualization_msgs::Marker marker;
    marker.header = cloud.header;
    marker.ns = "kinect3d_model";
    marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
    marker.action = visualization_msgs::Marker::ADD;
    marker.pose.orientation.w = 1.0;
    marker.scale.x = marker.scale.y = marker.scale.z = 1.0;
    marker.color.a = 1.0;
    // rviz draws a Marker in one buffer; past marker_max_triangles every k-th triangle is shown (the files
    // keep them all).
    const size_t n = model.mesh.polygons.size();
    const size_t stride =
        marker_max_triangles_ > 0
            ? std::max<size_t>(1, (n + marker_max_triangles_ - 1) / static_cast<size_t>(marker_max_triangles_))
            : 1;
    for (size_t t = 0; t < n; t += stride) {
      const auto& poly = model.mesh.polygons[t];
      if (poly.vertices.size() != 3) continue;
      for (uint32_t idx : poly.vertices) {
        if (idx >= vertices.size()) continue;
        const kinect3d::ViewPoint& p = vertices[idx];
        geometry_msgs::Point q;
        q.x = p.x, q.y = p.y, q.z = p.z;
        std_msgs::ColorRGBA c;
        c.r = p.r / 255.f, c.g = p.g / 255.f, c.b = p.b / 255.f, c.a = 1.f;
        marker.points.push_back(q);
        marker.colors.push_back(c);
      }
    }
    marker.points.resize(marker.points.size() / 3 * 3);
    marker.colors.resize(marker.points.size());
    mesh_pub_.publish(marker);
  }

  void publishStatus(const std::string& stage, const std::string& message) {
    status_.header.stamp = ros::Time::now();
    status_.header.frame_id = "object";
    status_.stage = stage;
    status_.message = message;
    if (stage == "fusing" || stage == "waiting") status_.views = views_.size();
    status_pub_.publish(status_);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.stage == "failed")
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "model not built: " + status_.message);
    else if (status_.stage == "incomplete")
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, status_.message);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, status_.stage);
    stat.add("views", views_.size());
    stat.add("views taken", status_.views_taken);
    stat.add("not registered", status_.unregistered_views.size());
    stat.add("rejected by a stage", status_.rejected_views.size());
    stat.add("missing", status_.missing_views.size());
    stat.add("points", status_.points);
    stat.add("triangles", status_.triangles);
    stat.add("output_dir", output_dir_);
    stat.add("unsaved changes", changed_);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::ModelBuilderParameters builder_parameters_;
  std::string output_dir_;
  std::vector<std::string> formats_;
  bool build_on_final_ = true, save_on_shutdown_ = true;
  double progress_voxel_ = 0.003;
  int marker_max_triangles_ = 300000;
  ros::Subscriber views_sub_, poses_sub_, taken_sub_, rejected_sub_;
  uint32_t taken_ = 0;
  std::set<uint32_t> rejected_;  ///< views a stage announced on scan/rejected
  ros::Publisher cloud_pub_, mesh_pub_, status_pub_;
  ros::ServiceServer build_srv_, views_srv_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  std::mutex mutex_;
  std::map<uint32_t, View> views_;
  bool changed_ = false, final_ = false;
  std::map<uint32_t, View> unregistered_;  ///< Views registration failed, by id, until the final poses.
  ros::Time last_stamp_;
  kinect3d::ModelStatus status_;
};

}  // namespace

KINECT3D_STAGE(ModelingNode, ModelingNodelet)
