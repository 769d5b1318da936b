# The ROS layer: message conversions, nodes and the `kinect3d` CLI. The only place that speaks ROS.
include_directories(${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})

# Conversions, bag reading and other ROS helpers shared by nodes and the CLI.
add_library(kinect3d_ros
  ros/bag_frame_source.cpp
  ros/conversions.cpp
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
)
set_target_properties(kinect3d_cli PROPERTIES OUTPUT_NAME kinect3d)
target_link_libraries(kinect3d_cli kinect3d_ros kinect3d_capture ${Boost_PROGRAM_OPTIONS_LIBRARY} ${catkin_LIBRARIES})
target_link_libraries(kinect3d_cli kinect3d_denoise)  # denoise stage
target_link_libraries(kinect3d_cli kinect3d_registration)  # registration stage
# registration stage: Open3D (RANSAC-FPFH + coloured ICP) is the benchmark's outside baseline only,
# in its own small library so nothing else links it; without Open3D the benchmark skips that method.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_library(kinect3d_open3d_baseline STATIC cli/open3d_registration_baseline.cpp)
  target_include_directories(kinect3d_open3d_baseline PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(kinect3d_open3d_baseline kinect3d_registration Open3D::Open3D)
  target_link_libraries(kinect3d_cli kinect3d_open3d_baseline)
  target_compile_definitions(kinect3d_cli PRIVATE KINECT3D_HAVE_OPEN3D)
endif()
target_link_libraries(kinect3d_cli kinect3d_modeling)  # modeling stage

# ---- nodes: one per stage ---------------------------------------------------------------------
# capture stage
foreach(node driver view_selector segmentation)
  add_executable(${node} nodes/${node}_node.cpp)
  add_dependencies(${node} ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(${node} kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})
  install(TARGETS ${node} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()
# denoise stage
add_executable(denoise nodes/denoise_node.cpp)
add_dependencies(denoise ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
target_link_libraries(denoise kinect3d_ros kinect3d_denoise ${catkin_LIBRARIES})
install(TARGETS denoise RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
add_executable(superres nodes/superres_node.cpp)
add_dependencies(superres ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(superres kinect3d_ros kinect3d_denoise ${catkin_LIBRARIES})
install(TARGETS superres RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# registration stage
add_executable(pairwise_registration nodes/pairwise_registration_node.cpp)
add_dependencies(pairwise_registration ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(pairwise_registration kinect3d_ros kinect3d_registration ${catkin_LIBRARIES})
install(TARGETS pairwise_registration RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
add_executable(global_alignment nodes/global_alignment_node.cpp)
add_dependencies(global_alignment ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(global_alignment kinect3d_ros kinect3d_registration ${catkin_LIBRARIES})
install(TARGETS global_alignment RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# modeling stage
add_executable(modeling nodes/modeling_node.cpp)
add_dependencies(modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(modeling kinect3d_ros kinect3d_modeling ${catkin_LIBRARIES})
install(TARGETS modeling RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS kinect3d_ros kinect3d_cli
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
