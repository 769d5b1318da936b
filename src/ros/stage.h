#pragma once
// The one piece the stages of the node graph share (view_selector, segmentation, denoise, superres,
// pairwise_registration, global_alignment, modeling). A stage is a class built from its node handles
// that supplies only what is its own (its parameters, its callbacks, its diagnostics task); this
// header gives it the rest:
//   - a nodelet, kinect3d/<Name>Nodelet (KINECT3D_STAGE below), so the stages can share one process
//     (pipeline.launch.xml manager:=...): views then pass between them as shared pointers, unserialised;
//   - its node executable: src/nodes/stage_main.cpp loads the same nodelet on its own (as `nodelet
//     standalone` does), so a process per stage runs exactly the code of the nodelet;
//   - the parameter table -> ROS parameters loop (loadParamTable; with the `method` and `depth_encoding`
//     parameters, loadMethodParams), the diagnostics updater on the stage's
//     handles (StageDiagnostics); the view-in -> stage -> view-out guard and view accounting are
//     ros/view_guard.h (ViewFlow);
//   - Stage::finish(), called when the nodelet is unloaded or the process ends (Ctrl-C): modeling writes
//     what it built.
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <variant>

#include <diagnostic_updater/diagnostic_updater.h>
#include <nodelet/nodelet.h>
#include <ros/master.h>
#include <ros/ros.h>

#include "kinect3d_capture/error.h"

namespace kinect3d::ros_stage {

/// Base of every stage class: constructed from (node handle, private node handle), torn down by finish().
class Stage {
 public:
  virtual ~Stage() = default;
  /// Called once before the stage is destroyed (nodelet unloaded, node shut down).
  virtual void finish() {}
};

/// Reads each entry {name, value} of a stage's parameter table (value a pointer to a double, int or
/// bool field of the stage's parameters struct, holding its default) from the private ROS parameter of
/// the same name, and appends ", name value" to `log` for the stage's start-up line.
template <class Table>
void loadParamTable(const ros::NodeHandle& pnh, const Table& table, std::ostream& log) {
  for (const auto& ref : table) {
    std::visit(
        [&](auto* field) {
          pnh.param(ref.name, *field, *field);
          log << ", " << ref.name << " " << *field;
        },
        ref.value);
  }
}

/// The start-up parameters of a stage whose parameters struct has a `method` (an enum with toString) and a
/// parameter table, and which publishes views: the private ROS parameter `method` (default: toString of
/// `params.method`), parsed by `parse_method` (a name it does not know is its InputError, so the stage does
/// not start); every entry of `make_table(params)` (loadParamTable); and `depth_encoding` (default 32FC1)
/// into `depth_encoding`. Returns "method M, name value, ..., depth_encoding E" for the stage's start-up line.
template <class Params, class ParseMethod, class MakeTable>
std::string loadMethodParams(const ros::NodeHandle& pnh, Params& params, ParseMethod parse_method, MakeTable make_table,
                             std::string& depth_encoding) {
  std::string method;
  pnh.param<std::string>("method", method, toString(params.method));
  params.method = parse_method(method);
  std::ostringstream log;
  log << "method " << method;
  loadParamTable(pnh, make_table(params), log);
  pnh.param<std::string>("depth_encoding", depth_encoding, "32FC1");
  log << ", depth_encoding " << depth_encoding;
  return log.str();
}

/// A stage's /diagnostics: one task (the stage's own diagnose method), named after the stage and
/// updated every `period` seconds of wall time (a bag paused under sim time still reports).
class StageDiagnostics {
 public:
  template <class Owner>
  StageDiagnostics(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& stage, const std::string& task,
                   Owner* owner, void (Owner::*diagnose)(diagnostic_updater::DiagnosticStatusWrapper&),
                   double period = 1.0)
      : updater_(nh, pnh, stage) {
    updater_.setHardwareID(stage);
    updater_.add(task, owner, diagnose);
    timer_ = nh.createWallTimer(ros::WallDuration(period), [this](const ros::WallTimerEvent&) { updater_.update(); });
  }
  void update() { updater_.update(); }

 private:
  diagnostic_updater::Updater updater_;
  ros::WallTimer timer_;
};

/// The nodelet of stage class S (constructed in onInit from the nodelet's handles: the single-threaded
/// callback queue, so a stage's callbacks never run concurrently, as in its own process).
template <class S>
class StageNodelet : public nodelet::Nodelet {
 public:
  ~StageNodelet() override {
    if (stage_) stage_->finish();
  }

 private:
  void onInit() override {
    try {
      stage_ = std::make_unique<S>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const InputError& e) {  // a bad parameter: say which, and do not start
      NODELET_FATAL_STREAM(e.what());
      throw;
    }
  }
  std::unique_ptr<S> stage_;
};

/// Waits (at most `timeout` s of wall time) until every node the master lists as a subscriber of `pub`'s
/// topic is connected to it. A stage restarted mid-scan (respawn) is otherwise fed its first view before
/// the stages downstream have connected to its new publisher, and roscpp drops a message published
/// before a subscriber connects: the view would reach some stages and not others. At first launch the
/// master lists no subscribers yet, so this returns at once. A node in a manager counts as one subscriber
/// however many of its nodelets subscribe; a stale registration of a dead node costs the timeout.
inline void waitForSubscribers(const ros::Publisher& pub, double timeout) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false) || payload.size() < 2) return;
  int listed = 0;
  XmlRpc::XmlRpcValue& subscribers = payload[1];
  for (int i = 0; i < subscribers.size(); ++i) {
    if (static_cast<std::string>(subscribers[i][0]) == pub.getTopic()) listed = subscribers[i][1].size();
  }
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && static_cast<int>(pub.getNumSubscribers()) < listed && ros::WallTime::now() < deadline)
    ros::WallDuration(0.01).sleep();
  if (static_cast<int>(pub.getNumSubscribers()) < listed)
    ROS_WARN_STREAM(ros::this_node::getName()
                    << ": " << pub.getNumSubscribers() << " of the " << listed << " subscribers of " << pub.getTopic()
                    << " connected in " << timeout << " s; a view published now may not reach the others");
}

}  // namespace kinect3d::ros_stage

/// Declares kinect3d::NODELET, the nodelet of stage class STAGE, and exports it to pluginlib
/// (nodelet_plugins.xml lists it).
#define KINECT3D_STAGE(STAGE, NODELET)                                  \
  namespace kinect3d {                                                  \
  class NODELET : public ::kinect3d::ros_stage::StageNodelet<STAGE> {}; \
  }                                                                     \
  PLUGINLIB_EXPORT_CLASS(kinect3d::NODELET, nodelet::Nodelet)
