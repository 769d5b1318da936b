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
  cli/bench_alignment_command.cpp
  cli/pcl_alignment_baselines.cpp  # the alignment benchmark's PCL ELCH and LUM baselines
  # modeling stage
  cli/reconstruct_command.cpp
  cli/evaluate_command.cpp
  cli/evaluate_self_test.cpp
  cli/experiment_command.cpp
  cli/bench_reconstruct_command.cpp  # end-to-end speed and memory beside the KinectFusion-style baseline
  cli/bench_fusion_command.cpp  # the model's error per stage at the ground-truth poses, signed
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

# ---- nodes and nodelets: one per stage -----------------------------------------------------------
# The stages (ros/stage.h) are nodelets in one library, each over its nodes/NAME_node.cpp; the node
# executable NAME is nodes/stage_main.cpp loading that nodelet in its own process.
add_library(kinect3d_nodelets
  nodes/view_selector_node.cpp nodes/segmentation_node.cpp  # capture stage
  nodes/denoise_node.cpp nodes/superres_node.cpp  # denoise stage
  nodes/pairwise_registration_node.cpp nodes/global_alignment_node.cpp  # registration stage
  nodes/modeling_node.cpp  # modeling stage
)
add_dependencies(kinect3d_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
target_link_libraries(kinect3d_nodelets kinect3d_ros kinect3d_capture kinect3d_denoise kinect3d_registration
  kinect3d_modeling ${catkin_LIBRARIES})
install(TARGETS kinect3d_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES ${PROJECT_SOURCE_DIR}/nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# kinect3d_stage_node(NAME NODELET): the executable NAME running nodelet kinect3d/NODELET.
function(kinect3d_stage_node name nodelet)
  add_executable(${name} nodes/stage_main.cpp)
  target_compile_definitions(${name} PRIVATE KINECT3D_STAGE_NAME="${name}" KINECT3D_STAGE_NODELET="kinect3d/${nodelet}")
  add_dependencies(${name} kinect3d_nodelets)  # loaded at run time through pluginlib
  target_link_libraries(${name} ${catkin_LIBRARIES})
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()
kinect3d_stage_node(view_selector ViewSelectorNodelet)
kinect3d_stage_node(segmentation SegmentationNodelet)
kinect3d_stage_node(denoise DenoiseNodelet)
kinect3d_stage_node(superres SuperresNodelet)
kinect3d_stage_node(pairwise_registration PairwiseRegistrationNodelet)
kinect3d_stage_node(global_alignment GlobalAlignmentNodelet)
kinect3d_stage_node(modeling ModelingNodelet)

# The driver (capture stage) is a device node of its own.
add_executable(driver nodes/driver_node.cpp)
add_dependencies(driver ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(driver kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})
install(TARGETS driver RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS kinect3d_ros kinect3d_cli
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
