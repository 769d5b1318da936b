# The ROS layer: message conversions, nodes and the `kinect3d` CLI. The only place that speaks ROS.
include_directories(${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})

# Conversions, bag reading and other ROS helpers shared by nodes and the CLI.
add_library(kinect3d_ros
  ros/bag_frame_source.cpp
  ros/conversions.cpp
  ros/frame_stream_monitor.cpp  # view_selector: frames dropped or without partners, named
  ros/bag_writer.cpp  # capture stage: simulated scans as driver-topic bags
)
add_dependencies(kinect3d_ros ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})

# ---- the kinect3d CLI: one file per subcommand --------------------------------------------------
add_executable(kinect3d_cli
  cli/main.cpp
  cli/info_command.cpp
  # capture stage
  cli/record_command.cpp
  cli/segment_command.cpp
  cli/simulate_command.cpp
  # denoise stage
  cli/denoise_command.cpp
  cli/bench_denoise_command.cpp
  cli/superres_command.cpp
  cli/bench_superres_command.cpp
  # registration stage
  cli/register_command.cpp
  cli/align_command.cpp
  cli/register_clouds_command.cpp
  cli/bench_registration_command.cpp
  # modeling stage
  cli/reconstruct_command.cpp
  cli/evaluate_command.cpp
  cli/evaluate_self_test.cpp
  cli/experiment_command.cpp
)
set_target_properties(kinect3d_cli PROPERTIES OUTPUT_NAME kinect3d)
target_link_libraries(kinect3d_cli kinect3d_ros kinect3d_capture ${Boost_PROGRAM_OPTIONS_LIBRARY} ${catkin_LIBRARIES})
target_link_libraries(kinect3d_cli kinect3d_denoise)  # denoise stage
target_link_libraries(kinect3d_cli kinect3d_registration)  # registration stage
# registration stage: Open3D (RANSAC-FPFH + coloured ICP) is the benchmark's outside baseline only, and the
# KinectFusion-style baseline of `experiment` (modeling stage); in its own small library so nothing else links
# it; without Open3D the benchmark skips that method and `experiment` the KinFu column.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  # modeling stage: the KinectFusion-style baseline of `kinect3d experiment` (RGB-D odometry + TSDF).
  add_library(kinect3d_open3d_baseline STATIC cli/open3d_registration_baseline.cpp cli/open3d_kinfu_baseline.cpp)
  target_include_directories(kinect3d_open3d_baseline PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(kinect3d_open3d_baseline kinect3d_registration Open3D::Open3D)
  target_link_libraries(kinect3d_cli kinect3d_open3d_baseline)
  target_compile_definitions(kinect3d_cli PRIVATE KINECT3D_HAVE_OPEN3D)
endif()
target_link_libraries(kinect3d_cli kinect3d_modeling)  # modeling stage

# ---- nodes: one per stage ---------------------------------------------------------------------
# kinect3d_node(NAME STAGE_LIBRARY [EXTRA_DEPENDENCIES...]): nodes/NAME_node.cpp, linked to its stage.
function(kinect3d_node name library)
  add_executable(${name} nodes/${name}_node.cpp)
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${ARGN})
  target_link_libraries(${name} kinect3d_ros ${library} ${catkin_LIBRARIES})
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()
# capture stage
foreach(node driver view_selector segmentation)
  kinect3d_node(${node} kinect3d_capture)
endforeach()
# denoise stage
kinect3d_node(denoise kinect3d_denoise ${PROJECT_NAME}_gencfg)
kinect3d_node(superres kinect3d_denoise)
# registration stage
kinect3d_node(pairwise_registration kinect3d_registration)
kinect3d_node(global_alignment kinect3d_registration)
# modeling stage
kinect3d_node(modeling kinect3d_modeling)

install(TARGETS kinect3d_ros kinect3d_cli
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
