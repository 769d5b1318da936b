// global_alignment: thesis 3.2.3 once a scan is complete. Collects the kinect3d/RegisteredView
// messages of `registration/views` (clouds and pairwise poses) and the SIFT features of the processed
// colour views of `frames_topic` (for the SIFT pairs of the loop edge; only the features are kept, not
// the images); when `scan/complete` has arrived and every view taken (`scan/taken`) has come on
// `registration/views` or was announced on `scan/rejected` (registration lags the capture, and views
// are queued, not dropped), or when views are still missing `missing_timeout` seconds after the last
// one came (they were lost: a stage was killed mid-view; the warning names them), or on the
// `alignment/run` service, it detects the loop closure (Algorithm 3.1), distributes the loop's error
// (eqs. 3.3-3.4, kinect3d_registration/global_alignment.h) and publishes the corrected poses of the
// registered views on `alignment/poses` (kinect3d/ViewPoses, latched, final = true). Without a loop
// closure the pairwise poses are published as final, with a warning saying why. pairwise_registration
// re-publishes its kinect3d_view_<k> frames on /tf_static from these poses, so one node owns each
// frame. A view with id 0 after a finished alignment starts a new scan. Parameters:
// launch/config/global_alignment.yaml.
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include <diagnostic_updater/diagnostic_updater.h>
#include <pcl_conversions/pcl_conversions.h>
#include <ros/ros.h>
#include <std_msgs/Empty.h>
#include <std_msgs/UInt32.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <pluginlib/class_list_macros.hpp>

#include "kinect3d/RGBDView.h"
#include "kinect3d/RegisteredView.h"
#include "kinect3d/ViewPoses.h"
#include "kinect3d/ViewRejected.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/global_alignment.h"
#include "ros/conversions.h"
#include "ros/stage.h"
#include "ros/view_guard.h"

namespace {

class GlobalAlignmentNode : public kinect3d::ros_stage::Stage {
 public:
  GlobalAlignmentNode(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {
    kinect3d::GlobalAlignmentParameters& p = parameters_;
    pnh_.param<std::string>("frames_topic", frames_topic_, "superres");
    pnh_.param("use_sift", use_sift_, true);
    pnh_.param("settle_time", settle_time_, 3.0);
    pnh_.param("missing_timeout", missing_timeout_, 60.0);
    pnh_.param("overlap_distance", p.loop.overlap_distance, p.loop.overlap_distance);
    pnh_.param("min_overlap", p.loop.min_overlap, p.loop.min_overlap);
    pnh_.param("min_loop_fraction", p.loop.min_loop_fraction, p.loop.min_loop_fraction);
    pnh_.param("max_iterations", p.max_iterations, p.max_iterations);
    pnh_.param("rotation_tolerance_deg", p.rotation_tolerance_deg, p.rotation_tolerance_deg);
    pnh_.param("translation_tolerance", p.translation_tolerance, p.translation_tolerance);
    pnh_.param("min_fitness", p.min_fitness, p.min_fitness);
    pnh_.param("max_rmse", p.max_rmse, p.max_rmse);
    pnh_.param("max_correction_deg", p.max_correction_deg, p.max_correction_deg);
    pnh_.param("max_correction_translation", p.max_correction_translation, p.max_correction_translation);
    std::string method = kinect3d::toString(p.method), motion = kinect3d::toString(p.motion), loss = "cauchy";
    pnh_.param("method", method, method);
    pnh_.param("motion", motion, motion);
    pnh_.param("turntable_step_deg", p.turntable_step_deg, p.turntable_step_deg);
    pnh_.param("neighbours", p.posegraph.neighbours, p.posegraph.neighbours);
    pnh_.param("robust_loss", loss, loss);
    pnh_.param("refine_views", p.posegraph.refine_views, p.posegraph.refine_views);
    pnh_.param("refine_rounds", p.posegraph.refinement.max_rounds, p.posegraph.refinement.max_rounds);
    pnh_.param("refine_axis", p.posegraph.refine_axis, p.posegraph.refine_axis);
    pnh_.param("axis_pairs", p.posegraph.axis_pairs_per_view, p.posegraph.axis_pairs_per_view);
    pnh_.param("refine_points", p.posegraph.refinement.points_per_direction,
               p.posegraph.refinement.points_per_direction);
    if (p.posegraph.refinement.max_rounds < 1)
      throw kinect3d::InputError("global_alignment: refine_rounds must be >= 1");
    if (p.posegraph.axis_pairs_per_view < 1) throw kinect3d::InputError("global_alignment: axis_pairs must be >= 1");
    if (p.posegraph.refinement.points_per_direction < 10)
      throw kinect3d::InputError("global_alignment: refine_points must be >= 10");
    p.method = kinect3d::parseGlobalMethod(method);
    p.motion = kinect3d::parseMotionModel(motion);
    p.posegraph.graph.loss = kinect3d::parseRobustLoss(loss);
    if (p.turntable_step_deg < 0.0 || p.turntable_step_deg >= 180.0)
      throw kinect3d::InputError("global_alignment: turntable_step_deg must be in [0, 180)");
    if (p.turntable_step_deg > 0.0 && p.motion == kinect3d::MotionModel::kAuto)
      p.motion = kinect3d::MotionModel::kTurntable;
    if (settle_time_ < 0.0) throw kinect3d::InputError("global_alignment: settle_time must be >= 0");
    if (p.max_iterations < 1) throw kinect3d::InputError("global_alignment: max_iterations must be >= 1");

    views_sub_ = nh_.subscribe("registration/views", kinect3d::ros_conversions::kViewQueueSize,
                               &GlobalAlignmentNode::onRegisteredView, this);
    if (use_sift_)
      frames_sub_ =
          nh_.subscribe(frames_topic_, kinect3d::ros_conversions::kViewQueueSize, &GlobalAlignmentNode::onFrame, this);
    taken_sub_ = nh_.subscribe("scan/taken", 1, &GlobalAlignmentNode::onTaken, this);
    rejected_sub_ = nh_.subscribe("scan/rejected", 100, &GlobalAlignmentNode::onRejected, this);
    complete_sub_ = nh_.subscribe("scan/complete", 1, &GlobalAlignmentNode::onComplete, this);
    poses_pub_ = nh_.advertise<kinect3d::ViewPoses>("alignment/poses", 1, true);
    run_srv_ = nh_.advertiseService("alignment/run", &GlobalAlignmentNode::onRun, this);
    ROS_INFO_STREAM(
        "global_alignment: " << views_sub_.getTopic() << (use_sift_ ? " + " + frames_sub_.getTopic() : "") << " on "
                             << complete_sub_.getTopic() << " -> " << poses_pub_.getTopic() << "; settle_time "
                             << settle_time_ << " s, missing_timeout " << missing_timeout_ << " s, use_sift "
                             << use_sift_ << ", method " << method << ", motion " << motion << ", turntable_step_deg "
                             << p.turntable_step_deg << ", neighbours " << p.posegraph.neighbours << ", refine_axis "
                             << p.posegraph.refine_axis << ", axis_pairs " << p.posegraph.axis_pairs_per_view
                             << ", refine_views " << p.posegraph.refine_views << ", robust_loss " << loss
                             << ", overlap_distance " << p.loop.overlap_distance << ", min_overlap "
                             << p.loop.min_overlap << ", min_loop_fraction " << p.loop.min_loop_fraction
                             << ", max_iterations " << p.max_iterations << ", min_fitness " << p.min_fitness
                             << ", max_rmse " << p.max_rmse << ", max_correction_deg " << p.max_correction_deg
                             << ", max_correction_translation " << p.max_correction_translation);
    diagnostics_ = std::make_unique<kinect3d::ros_stage::StageDiagnostics>(
        nh_, pnh_, "global_alignment", "global alignment", this, &GlobalAlignmentNode::diagnose);
    timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { onTimer(); });
  }

 private:
  struct View {
    kinect3d::AlignmentView alignment;
    ros::Time stamp;
  };

  void startNewScanIfDone(uint32_t view_id) {
    if (view_id != 0 || !done_) return;
    ROS_INFO("global_alignment: view 0 again: a new scan starts");
    views_.clear();
    features_.clear();
    rejected_.clear();
    complete_ = done_ = false;
  }

  void onRegisteredView(const kinect3d::RegisteredView::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    startNewScanIfDone(msg->view_id);
    View v;
    v.stamp = msg->header.stamp;
    v.alignment.view_id = msg->view_id;
    v.alignment.registered = msg->result.success;
    Eigen::Isometry3d pose;
    tf2::fromMsg(msg->pose, pose);
    v.alignment.pose = pose.matrix();
    auto cloud = std::make_shared<kinect3d::ViewCloud>();
    try {
      pcl::fromROSMsg(msg->cloud, *cloud);
    } catch (const std::exception& e) {
      ROS_ERROR_STREAM("global_alignment: view " << msg->view_id << ": cloud unreadable (" << e.what()
                                                 << "); the view is not a loop vertex");
      v.alignment.registered = false;
    }
    v.alignment.cloud = cloud;
    views_[msg->view_id] = v;
    last_view_ = ros::WallTime::now();
  }

  void onFrame(const kinect3d::RGBDView::ConstPtr& msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      startNewScanIfDone(msg->view_id);
    }
    auto features = std::make_shared<kinect3d::SiftFeatures>();
    try {
      const kinect3d::RGBDFrame frame = kinect3d::ros_conversions::frameFromView(*msg);
      if (!frame.hasColor()) return;  // geometry only for this view
      kinect3d::SiftFeatureMatcher(parameters_.sift).extract(frame, *features);
    } catch (const std::exception& e) {  // the view is rejected upstream too; the loop edge goes without its SIFT
      ROS_WARN_STREAM("global_alignment: view " << msg->view_id << " on " << frames_sub_.getTopic()
                                                << " unusable for SIFT: " << e.what());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    features_[msg->view_id] = features;
  }

  void onTaken(const std_msgs::UInt32::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    taken_ = msg->data;
  }

  void onRejected(const kinect3d::ViewRejected::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    rejected_.insert(msg->view_id);
    last_view_ = ros::WallTime::now();
  }

  /// Views taken that neither arrived nor were announced rejected; mutex_ held.
  std::vector<uint32_t> outstanding() const {
    std::vector<uint32_t> ids;
    for (uint32_t id = 0; id < taken_; ++id)
      if (!views_.count(id) && !rejected_.count(id)) ids.push_back(id);
    return ids;
  }

  void onComplete(const std_msgs::Empty::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    complete_ = true;
    last_view_ = ros::WallTime::now();
    ROS_INFO_STREAM("global_alignment: scan complete; aligning " << settle_time_
                                                                 << " s after the last registered view");
  }

  void onTimer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!complete_ || done_) return;
      const double idle = (ros::WallTime::now() - last_view_).toSec();
      const std::vector<uint32_t> missing = outstanding();
      if (taken_ == 0) {  // no scan/taken (views fed by hand): registration has settled when it is quiet
        if (idle < settle_time_) return;
      } else if (!missing.empty()) {
        if (idle < missing_timeout_) return;  // still queued in a stage: views are held, not dropped
        std::string ids;
        for (uint32_t id : missing) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
        ROS_WARN_STREAM("global_alignment: " << missing.size() << " of " << taken_ << " views taken never reached "
                                             << views_sub_.getTopic() << " nor " << rejected_sub_.getTopic() << " in "
                                             << missing_timeout_ << " s (lost between stages): " << ids
                                             << "; aligning the " << views_.size() << " that did");
      } else if (idle < 0.5) {
        return;  // every view is accounted for; a moment for the last frames' SIFT features
      }
    }
    run();
    diagnostics_->update();
  }

  bool onRun(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    res.success = run();
    std::lock_guard<std::mutex> lock(mutex_);
    res.message = last_status_;
    return true;
  }

  // Aligns the views received so far and publishes the final poses; false when there is nothing to align.
  bool run() {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    std::vector<kinect3d::AlignmentView> views;
    std::vector<ros::Time> stamps;
    for (auto& [id, v] : views_) {  // std::map: scanning order
      auto it = features_.find(id);
      v.alignment.features = it != features_.end() ? it->second : nullptr;
      views.push_back(v.alignment);
      stamps.push_back(v.stamp);
    }
    if (views.empty()) {
      last_status_ = "no registered views to align";
      ROS_WARN_STREAM("global_alignment: " << last_status_);
      return false;
    }
    kinect3d::GlobalAlignmentResult result;
    try {
      kinect3d::GlobalAlignment(parameters_).compute(views, result);
    } catch (const std::exception& e) {  // keep the pairwise poses rather than nothing
      result.poses.clear();
      for (const auto& v : views) result.poses.push_back(v.pose);
      result.status = std::string("failed (") + e.what() + "); pairwise poses kept";
    }
    last_status_ = result.status;
    aligned_ = result.aligned;
    last_ms_ = result.milliseconds;
    if (result.aligned)
      ROS_INFO_STREAM("global_alignment: " << result.status << " (" << result.milliseconds << " ms)");
    else
      ROS_WARN_STREAM("global_alignment: " << result.status);

    kinect3d::ViewPoses out;
    out.header.stamp = stamps.back();
    out.header.frame_id = "object";
    for (size_t i = 0; i < views.size(); ++i) {
      // A view without a trusted pose (failed, angle undetermined) never becomes a frame; recovered views
      // and views placed by a known turntable step do.
      const kinect3d::ViewPoseStatus st =
          i < result.view_status.size()
              ? result.view_status[i]
              : (views[i].registered ? kinect3d::ViewPoseStatus::kRegistered : kinect3d::ViewPoseStatus::kFailed);
      if (st != kinect3d::ViewPoseStatus::kRegistered && st != kinect3d::ViewPoseStatus::kRecovered &&
          st != kinect3d::ViewPoseStatus::kFromStep) {
        if (i < result.view_message.size())
          ROS_WARN_STREAM("global_alignment: view " << views[i].view_id << ": " << result.view_message[i]);
        continue;
      }
      if (st != kinect3d::ViewPoseStatus::kRegistered)
        ROS_INFO_STREAM("global_alignment: view " << views[i].view_id << ": " << result.view_message[i]);
      out.view_ids.push_back(views[i].view_id);
      out.poses.push_back(tf2::toMsg(Eigen::Isometry3d(result.poses[i])));
    }
    if (result.aligned) {
      kinect3d::LoopClosure loop;
      loop.start = result.start_view;
      loop.end = result.end_view;
      loop.overlap_fraction = static_cast<float>(result.loop.overlap);
      loop.correction = tf2::eigenToTransform(Eigen::Isometry3d(result.correction)).transform;
      out.loop_closures.push_back(loop);
    }
    out.iterations = result.iterations;
    out.final = true;
    poses_pub_.publish(out);
    published_ = out.view_ids.size();
    return true;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!done_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, complete_ ? "settling" : "collecting views");
    else if (aligned_)
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "aligned");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no loop closure: pairwise poses published");
    stat.add("views", views_.size());
    stat.add("views taken", taken_);
    stat.add("rejected upstream", rejected_.size());
    stat.add("outstanding", outstanding().size());
    stat.add("views with SIFT features", features_.size());
    stat.add("published poses", published_);
    stat.add("last status", last_status_);
    stat.add("last ms", last_ms_);
  }

  ros::NodeHandle nh_, pnh_;
  kinect3d::GlobalAlignmentParameters parameters_;
  std::string frames_topic_;
  bool use_sift_ = true;
  double settle_time_ = 3.0, missing_timeout_ = 60.0;
  ros::Subscriber views_sub_, frames_sub_, complete_sub_, taken_sub_, rejected_sub_;
  uint32_t taken_ = 0;
  std::set<uint32_t> rejected_;
  ros::Publisher poses_pub_;
  ros::ServiceServer run_srv_;
  std::unique_ptr<kinect3d::ros_stage::StageDiagnostics> diagnostics_;
  ros::WallTimer timer_;
  std::mutex mutex_;
  std::map<uint32_t, View> views_;
  std::map<uint32_t, std::shared_ptr<const kinect3d::SiftFeatures>> features_;
  bool complete_ = false, done_ = false, aligned_ = false;
  ros::WallTime last_view_;
  std::string last_status_ = "waiting";
  double last_ms_ = 0.0;
  size_t published_ = 0;
};

}  // namespace

KINECT3D_STAGE(GlobalAlignmentNode, GlobalAlignmentNodelet)
