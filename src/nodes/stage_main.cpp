// The executable of one stage (compiled once per stage with KINECT3D_STAGE_NAME "denoise" and
// KINECT3D_STAGE_NODELET "kinect3d/DenoiseNodelet", src/CMakeLists.txt): loads the stage's nodelet in this
// process under the node's own name, remappings and parameters, as `nodelet standalone` does, so the
// stage runs the same code as a process of its own or in a manager beside the others (ros/stage.h).
#include <exception>

#include <nodelet/loader.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, KINECT3D_STAGE_NAME);
  nodelet::Loader loader(false);  // no load/unload services: this process runs one stage
  const nodelet::M_string remappings(ros::names::getRemappings());
  nodelet::V_string args(argv + 1, argv + argc);
  try {
    if (!loader.load(ros::this_node::getName(), KINECT3D_STAGE_NODELET, remappings, args)) return 1;
  } catch (const std::exception& e) {  // the stage refused its parameters (it logged which) or failed to start
    ROS_FATAL_STREAM(KINECT3D_STAGE_NAME << ": " << e.what());
    return 1;
  }
  ros::spin();
  return 0;  // ~Loader unloads the nodelet: Stage::finish() runs (modeling writes what it built)
}
