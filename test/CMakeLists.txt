# Tests of the ROS layer: gtests that need no master, and node-graph tests (rostest).
catkin_add_gtest(kinect3d_ros_test
  ../kinect3d_capture/test/test_main.cpp
  bag_frame_source_test.cpp
  cli_info_test.cpp
)
target_include_directories(kinect3d_ros_test PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/test/include ${catkin_INCLUDE_DIRS})
target_compile_definitions(kinect3d_ros_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
target_compile_definitions(kinect3d_ros_test PRIVATE KINECT3D_CLI="$<TARGET_FILE:kinect3d_cli>")
add_dependencies(kinect3d_ros_test kinect3d_cli)
target_link_libraries(kinect3d_ros_test kinect3d_ros ${catkin_LIBRARIES})

# Node-graph tests (rostest): each .test starts the nodes it checks and a checker.
