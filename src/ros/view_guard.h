#pragma once
// One way for the per-view stages (segmentation, denoise, superres, pairwise_registration) to keep a
// bad view from taking the node down, and to account for every view: nothing the user captured is lost
// because one view was odd, and nothing disappears without a word.
#include <exception>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <ros/console.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>

#include "kinect3d/ViewRejected.h"
#include "kinect3d_capture/error.h"

namespace kinect3d::ros_conversions {

/// Queue length of every view topic (views, segmented, denoised, superres, registration/views) for
/// subscribers and publishers alike: 0 is unbounded in roscpp. A scan is 15-75 views and each is the
/// user's capture, so a stage that falls behind holds them; a bounded queue would drop the oldest.
constexpr uint32_t kViewQueueSize = 0;

/// Runs `process` for view `view_id` that arrived on `topic`. An InputError (wrong encoding, sizes,
/// no valid depth: the message is at fault) is logged as "rejected", any other exception (a library
/// failing on odd data) as "failed", both naming the node, view, topic and fault; `reason` gets the
/// fault. Returns false when the view was not processed.
template <class Process>
bool guardView(const std::string& node, unsigned int view_id, const std::string& topic, Process&& process,
               std::string* reason = nullptr) {
  try {
    process();
    return true;
  } catch (const InputError& e) {
    ROS_ERROR_STREAM(node << ": view " << view_id << " on " << topic << " rejected: " << e.what());
    if (reason) *reason = std::string("rejected: ") + e.what();
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM(node << ": view " << view_id << " on " << topic << " failed: " << e.what());
    if (reason) *reason = std::string("failed: ") + e.what();
  }
  return false;
}

/// The accounting of one stage's view input. Views travel in capture order (view_id 0, 1, ...), so an
/// id that skips ahead names the views that never arrived: rejected by an upstream stage (which said
/// so on `scan/rejected`) or lost. A view this stage cannot process is published on `scan/rejected`
/// (kinect3d/ViewRejected), so the stages downstream (global_alignment, modeling) know it will not come
/// rather than wait for it or take it for lost. View 0 again starts a new scan.
class ViewFlow {
 public:
  ViewFlow(ros::NodeHandle& nh, std::string node) : node_(std::move(node)) {
    rejected_pub_ = nh.advertise<kinect3d::ViewRejected>("scan/rejected", 100);
  }

  /// Call first for every view arriving on `topic`; warns about the ids skipped since the last one.
  void arrived(uint32_t view_id, const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (view_id == 0) next_ = 0, missing_.clear();
    if (view_id > next_) {
      std::ostringstream ids;
      for (uint32_t id = next_; id < view_id; ++id) ids << (id > next_ ? ", " : "") << id, missing_.insert(id);
      ROS_WARN_STREAM(node_ << ": view " << view_id << " arrived on " << topic << " but view(s) " << ids.str()
                            << " never did (rejected upstream, or lost)");
    }
    missing_.erase(view_id);
    next_ = std::max(next_, view_id + 1);
    ++views_;
  }

  /// guardView, and on failure the view is announced on scan/rejected with the reason.
  template <class Process>
  bool process(uint32_t view_id, const std_msgs::Header& header, const std::string& topic, Process&& process) {
    std::string reason;
    if (guardView(node_, view_id, topic, std::forward<Process>(process), &reason)) return true;
    reject(view_id, header, reason);
    return false;
  }

  /// A view this stage does not pass on (a fault, or a user's choice such as segmentation's on_failure drop).
  void reject(uint32_t view_id, const std_msgs::Header& header, const std::string& reason) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++rejected_;
    }
    kinect3d::ViewRejected msg;
    msg.header = header;
    msg.view_id = view_id;
    msg.node = node_;
    msg.reason = reason;
    rejected_pub_.publish(msg);
  }

  size_t rejected() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return rejected_;
  }
  size_t missing() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return missing_.size();
  }

  /// Adds the counts to a stage's diagnostics; `views in`, `rejected`, `missing upstream` (+ their ids).
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) const {
    std::lock_guard<std::mutex> lock(mutex_);
    stat.add("views in", views_);
    stat.add("rejected", rejected_);
    stat.add("missing upstream", missing_.size());
    if (!missing_.empty()) {
      std::ostringstream ids;
      for (uint32_t id : missing_) ids << (ids.tellp() > 0 ? ", " : "") << id;
      stat.add("missing view ids", ids.str());
    }
  }

 private:
  std::string node_;
  ros::Publisher rejected_pub_;
  mutable std::mutex mutex_;
  uint32_t next_ = 0;
  std::set<uint32_t> missing_;
  size_t views_ = 0, rejected_ = 0;
};

}  // namespace kinect3d::ros_conversions
