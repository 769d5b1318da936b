#pragma once
// One way for the per-view nodes (segmentation, denoise, superres, pairwise_registration) to keep a
// bad view from taking the node down: nothing the user captured is lost because one view was odd.
#include <exception>
#include <string>

#include <ros/console.h>

#include "kinect3d_capture/error.h"

namespace kinect3d::ros_conversions {

/// Runs `process` for view `view_id` that arrived on `topic`. An InputError (wrong encoding, sizes,
/// no valid depth: the message is at fault) is logged as "rejected", any other exception (a library
/// failing on odd data) as "failed", both naming the node, view, topic and fault. Returns false when
/// the view was not processed; the caller counts it and goes on with the next view.
template <class Process>
bool guardView(const std::string& node, unsigned int view_id, const std::string& topic, Process&& process) {
  try {
    process();
    return true;
  } catch (const InputError& e) {
    ROS_ERROR_STREAM(node << ": view " << view_id << " on " << topic << " rejected: " << e.what());
  } catch (const std::exception& e) {
    ROS_ERROR_STREAM(node << ": view " << view_id << " on " << topic << " failed: " << e.what());
  }
  return false;
}

}  // namespace kinect3d::ros_conversions
