cmake_minimum_required(VERSION 3.16)
project(kinect3d)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(KINECT3D_ROS_COMPONENTS
  roscpp rosbag std_msgs std_srvs sensor_msgs geometry_msgs visualization_msgs diagnostic_msgs
  diagnostic_updater tf2 tf2_ros tf2_eigen tf2_msgs cv_bridge image_transport message_filters
  dynamic_reconfigure pcl_conversions nodelet pluginlib rosgraph_msgs message_generation)
find_package(catkin REQUIRED COMPONENTS ${KINECT3D_ROS_COMPONENTS})

find_package(Eigen3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d ximgproc)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search features filters registration sample_consensus surface)
find_package(yaml-cpp REQUIRED)
find_package(Ceres REQUIRED)  # registration stage: the pose graph
find_package(OpenMP REQUIRED)  # registration stage: the pose graph's edges in parallel
find_package(Boost REQUIRED COMPONENTS program_options filesystem)
find_package(PkgConfig REQUIRED)

# ---- messages (kinect3d_msgs/) ---------------------------------------------------------------
add_message_files(DIRECTORY kinect3d_msgs/msg FILES
  RGBDView.msg PairwiseRegistration.msg RegisteredView.msg LoopClosure.msg ViewPoses.msg ModelStatus.msg
  ViewRejected.msg)
add_service_files(DIRECTORY kinect3d_msgs/srv FILES CaptureView.srv BuildModel.srv RegisteredViews.srv)
generate_messages(DEPENDENCIES std_msgs sensor_msgs geometry_msgs)

# Export the stage headers of the stages that have them.
set(KINECT3D_EXPORTED_INCLUDES)
foreach(stage capture denoise registration modeling)
  if(EXISTS "${PROJECT_SOURCE_DIR}/kinect3d_${stage}/include")
    list(APPEND KINECT3D_EXPORTED_INCLUDES kinect3d_${stage}/include)
  endif()
endforeach()
# dynamic_reconfigure (cfg/): generated before catkin_package so the Config headers are exported.
generate_dynamic_reconfigure_options(cfg/Denoise.cfg)

catkin_package(
  INCLUDE_DIRS ${KINECT3D_EXPORTED_INCLUDES}
  LIBRARIES kinect3d_capture kinect3d_denoise kinect3d_registration kinect3d_modeling
  CATKIN_DEPENDS message_runtime roscpp sensor_msgs geometry_msgs std_msgs
)

# Only the stage libraries' own headers plus OpenCV/PCL/Eigen: the stages never see ROS includes.
set(KINECT3D_STAGE_INCLUDES ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
add_definitions(${PCL_DEFINITIONS})

# Shared data for tests and benchmarks (../shared/data next to the repository); tests skip when absent.
# The source dir may be reached through the workspace symlink (build_ws/src/kinect3d): resolve it first.
# Override with -DKINECT3D_SHARED_DATA=... at configure time or $KINECT3D_SHARED_DATA at test time.
get_filename_component(KINECT3D_REAL_SOURCE_DIR "${PROJECT_SOURCE_DIR}" REALPATH)
set(KINECT3D_SHARED_DATA "${KINECT3D_REAL_SOURCE_DIR}/../shared/data" CACHE PATH "shared test and benchmark data")
get_filename_component(KINECT3D_SHARED_DATA "${KINECT3D_SHARED_DATA}" ABSOLUTE)

# ---- ROS-free stage libraries, upstream first --------------------------------------------------
add_subdirectory(kinect3d_capture)
add_subdirectory(kinect3d_denoise)
add_subdirectory(kinect3d_registration)
add_subdirectory(kinect3d_modeling)

# ---- the ROS layer: conversions, nodes and the CLI (src/) --------------------------------------
add_subdirectory(src)

# ---- node-graph tests (rostest) ---------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_subdirectory(test)
endif()

install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
