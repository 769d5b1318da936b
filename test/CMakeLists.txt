# Tests of the ROS layer: gtests that need no master, and node-graph tests (rostest).
catkin_add_gtest(kinect3d_ros_test
  ../kinect3d_capture/test/test_main.cpp
  bag_frame_source_test.cpp
  frame_stream_monitor_test.cpp
  cli_info_test.cpp
  cli_capture_test.cpp
  cli_align_test.cpp
  cli_model_test.cpp
  cli_bench_alignment_test.cpp
)
target_include_directories(kinect3d_ros_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/test/include ${catkin_INCLUDE_DIRS})
target_compile_definitions(kinect3d_ros_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
target_compile_definitions(kinect3d_ros_test PRIVATE KINECT3D_CLI="$<TARGET_FILE:kinect3d_cli>")
add_dependencies(kinect3d_ros_test kinect3d_cli)
target_link_libraries(kinect3d_ros_test kinect3d_ros ${catkin_LIBRARIES})

# Node-graph tests (rostest): each .test starts the nodes it checks and a checker.

# capture stage: the bag of `kinect3d simulate --bag` plays with rosbag play (driver topics, types, /tf_static).
catkin_add_executable_with_gtest(simulated_bag_checker simulated_bag_checker.cpp EXCLUDE_FROM_ALL)
target_include_directories(simulated_bag_checker PRIVATE ${catkin_INCLUDE_DIRS})
target_compile_definitions(simulated_bag_checker PRIVATE KINECT3D_CLI="$<TARGET_FILE:kinect3d_cli>")
add_dependencies(simulated_bag_checker kinect3d_cli)
target_link_libraries(simulated_bag_checker ${catkin_LIBRARIES})
add_rostest(simulated_bag.test DEPENDENCIES simulated_bag_checker)

# capture stage: driver (sim backend) -> view_selector (every_n) -> segmentation, masks against the simulator's truth.
catkin_add_executable_with_gtest(capture_pipeline_test capture_pipeline_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(capture_pipeline_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})
add_dependencies(capture_pipeline_test kinect3d_cli driver view_selector segmentation)
target_link_libraries(capture_pipeline_test kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})
add_rostest(capture_pipeline.test DEPENDENCIES capture_pipeline_test)

# capture stage: view_selector manual mode (capture_view, capture/finish) and the end of a dataset completing the scan.
catkin_add_executable_with_gtest(view_selector_manual_test view_selector_manual_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(view_selector_manual_test PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(view_selector_manual_test kinect3d_cli driver view_selector ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(view_selector_manual_test ${catkin_LIBRARIES})
add_rostest(view_selector_manual.test DEPENDENCIES view_selector_manual_test)

# when a scan ends with view_selector.yaml's defaults: under sim time at the bag's end (the clock silent), not
# when frames pause; live, never by itself (capture/finish).
catkin_add_executable_with_gtest(view_selector_end_test view_selector_end_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(view_selector_end_test PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(view_selector_end_test view_selector ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(view_selector_end_test ${catkin_LIBRARIES})
add_rostest(view_selector_end.test DEPENDENCIES view_selector_end_test)
add_rostest(view_selector_end.test ARGS sim_time:=false DEPENDENCIES view_selector_end_test)

# the replay path: a simulated bag played with clock through view_selector, segmentation, denoise, superres
# pairwise_registration, global_alignment and modeling; registered and aligned views against ground truth,
# /tf_static, scan/complete, the model files.
catkin_add_executable_with_gtest(replay_pipeline_test replay_pipeline_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(replay_pipeline_test PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(replay_pipeline_test kinect3d_cli view_selector segmentation denoise superres pairwise_registration
  global_alignment modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(replay_pipeline_test kinect3d_capture ${catkin_LIBRARIES})
add_rostest(replay_pipeline.test DEPENDENCIES replay_pipeline_test)
add_rostest(replay_pipeline.test ARGS manager:=kinect3d_manager DEPENDENCIES replay_pipeline_test kinect3d_nodelets)

# bad input: every view-processing node rejects each malformed view by name and keeps the good ones.
catkin_add_executable_with_gtest(bad_input_test bad_input_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(bad_input_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})
add_dependencies(bad_input_test segmentation denoise superres pairwise_registration ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(bad_input_test kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})
add_rostest(bad_input.test DEPENDENCIES bad_input_test)

# modeling keeps what was built: views received before a shutdown are written as a model.
catkin_add_executable_with_gtest(modeling_shutdown_test modeling_shutdown_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(modeling_shutdown_test PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(modeling_shutdown_test modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(modeling_shutdown_test kinect3d_registration kinect3d_capture ${catkin_LIBRARIES})
add_rostest(modeling_shutdown.test DEPENDENCIES modeling_shutdown_test)

# no view dropped between stages: a bag played at rate 4 with a CPU hog beside the stages; every view taken reaches
# the model and model/status accounts for each.
catkin_add_executable_with_gtest(views_kept_test views_kept_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(views_kept_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include ${catkin_INCLUDE_DIRS})
add_dependencies(views_kept_test kinect3d_cli view_selector segmentation denoise superres pairwise_registration
  global_alignment modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(views_kept_test ${catkin_LIBRARIES})
add_rostest(views_kept.test DEPENDENCIES views_kept_test)
# the same with the stages as nodelets in one manager (pipeline.launch.xml manager:=)
# (a stage cannot be stopped alone in the manager: the hog and rate 4 only)
add_rostest(views_kept.test ARGS manager:=kinect3d_manager pause_node:= min_backlog:=0 DEPENDENCIES views_kept_test kinect3d_nodelets)

# faults mid-scan: denoise and then pairwise_registration killed during a replay; the respawned graph builds the model
# with the views registered before and after, in one object frame, and model/status names the views lost.
catkin_add_executable_with_gtest(faults_test faults_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(faults_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include ${catkin_INCLUDE_DIRS})
add_dependencies(faults_test kinect3d_cli view_selector segmentation denoise superres pairwise_registration
  global_alignment modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(faults_test kinect3d_capture ${catkin_LIBRARIES})
add_rostest(faults.test DEPENDENCIES faults_test)

# Ctrl-C on roslaunch during a scan (the whole replay.launch) writes what was built.
catkin_add_gtest(kinect3d_launch_sigint_test ../kinect3d_capture/test/test_main.cpp launch_sigint_test.cpp)
target_compile_definitions(kinect3d_launch_sigint_test PRIVATE KINECT3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(kinect3d_launch_sigint_test kinect3d_cli view_selector segmentation denoise superres
  pairwise_registration global_alignment modeling)

# rviz with launch/config/kinect3d.rviz on Xvfb watches a replayed scan: alive to the end, the model drawn where it
# projects (screenshots with ImageMagick's import; skips where Xvfb cannot start).
catkin_add_executable_with_gtest(rviz_replay_test rviz_replay_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(rviz_replay_test PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(rviz_replay_test kinect3d_cli view_selector segmentation denoise superres pairwise_registration
  global_alignment modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(rviz_replay_test kinect3d_capture ${catkin_LIBRARIES})
add_rostest(rviz_replay.test DEPENDENCIES rviz_replay_test)

# every launch file parses and names packages and node types that exist (args without defaults, such as
# replay.launch's bag, are the user's to give)
find_package(roslaunch REQUIRED)
roslaunch_add_file_check(${PROJECT_SOURCE_DIR}/launch IGNORE_UNSET_ARGS
  DEPENDENCIES driver view_selector segmentation denoise superres pairwise_registration global_alignment modeling)

# bags from other drivers and datasets, and faults in the middle of a bag: a simulated scan's bag rewritten
# (test/scripts/bag_variant.py) and played through the remaps of pipeline.launch.xml (bag_variant.launch.xml).
catkin_add_executable_with_gtest(bag_variant_test bag_variant_test.cpp EXCLUDE_FROM_ALL)
target_include_directories(bag_variant_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})
add_dependencies(bag_variant_test kinect3d_cli view_selector segmentation denoise superres pairwise_registration
  global_alignment modeling ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(bag_variant_test kinect3d_ros kinect3d_capture ${catkin_LIBRARIES})
foreach(variant tum tum_rgb8 openni2_rect mono16 faults)
  add_rostest(bag_variant_${variant}.test DEPENDENCIES bag_variant_test)
endforeach()
# the faults in the middle of a bag, with the stages as nodelets
add_rostest(bag_variant_faults.test ARGS manager:=kinect3d_manager DEPENDENCIES bag_variant_test kinect3d_nodelets)

# launch/sim.launch (mesh:= on the virtual turntable, the driver's sim backend live) produces a model; the
# replay test's checker.
add_rostest(sim_launch.test DEPENDENCIES replay_pipeline_test driver)

# a camera host apart from the processing host: two network namespaces joined by a veth pair (root only).
add_rostest(two_hosts.test DEPENDENCIES kinect3d_cli view_selector segmentation denoise superres
  pairwise_registration global_alignment modeling)

# `catkin_make tests` builds the rostests' checkers too: scripts/test.sh builds `tests` on every core first, and
# run_tests would otherwise build each checker alone, one at a time, just before its test.
if(TARGET tests)
  add_dependencies(tests simulated_bag_checker capture_pipeline_test view_selector_manual_test view_selector_end_test
    replay_pipeline_test bad_input_test modeling_shutdown_test views_kept_test faults_test rviz_replay_test
    bag_variant_test)
endif()
