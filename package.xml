<?xml version="1.0"?>
<package format="2">
  <name>kinect3d</name>
  <version>0.1.0</version>
  <description>
    High-quality coloured 3D models of small objects from a limited number (15-75) of Kinect-class
    RGB-D views: green-screen capture, edge-aware depth denoising and super-resolution, SIFT + ICP
    registration with loop closure, MLS and meshing.
  </description>
  <maintainer email="kinect3d@example.org">kinect3d developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>message_filters</depend>
  <depend>rosgraph_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>pcl_conversions</depend>
  <depend>camera_calibration_parsers</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>nlohmann-json-dev</depend>
  <depend>boost</depend>
  <depend>libopenni2-dev</depend>
  <depend>libfreenect-dev</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>roslaunch</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>iproute2</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>open3d</test_depend>

  <export>
    <!-- the stages as nodelets (src/ros/stage.h) -->
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>

</package>
