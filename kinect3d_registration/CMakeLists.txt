# kinect3d_registration: features, SIFT + RANSAC coarse, ICP with the SIFT term (thesis 3.2.2), loop closure and
# global alignment (3.2.3).
add_library(kinect3d_registration
  src/adaptive_outlier_rejection.cpp
  src/depth_noise_model.cpp
  src/fpfh_registration.cpp
  src/global_alignment.cpp
  src/incremental_registration.cpp
  src/loop_closure_detector.cpp
  src/multiview_refinement.cpp
  src/nearest_neighbour_search.cpp
  src/partial_cloud.cpp
  src/pose_graph.cpp
  src/predicted_view_warp.cpp
  src/rigid_ransac.cpp
  src/sift_icp.cpp
  src/sift_matcher.cpp
  src/turntable_axis_refinement.cpp
  src/turntable_motion.cpp
)
target_include_directories(kinect3d_registration PUBLIC include ${KINECT3D_STAGE_INCLUDES})
target_link_libraries(kinect3d_registration PUBLIC kinect3d_capture ${OpenCV_LIBRARIES} ${PCL_COMMON_LIBRARIES}
  ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FEATURES_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
  ${PCL_REGISTRATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} Ceres::ceres OpenMP::OpenMP_CXX)
install(TARGETS kinect3d_registration ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(kinect3d_registration_test
    test/test_main.cpp
    test/adaptive_outlier_rejection_test.cpp
    test/depth_noise_model_test.cpp
    test/fpfh_registration_test.cpp
    test/global_alignment_test.cpp
    test/incremental_registration_test.cpp
    test/loop_closure_detector_test.cpp
    test/multiview_refinement_test.cpp
    test/nearest_neighbour_search_test.cpp
    test/partial_cloud_test.cpp
    test/pose_graph_test.cpp
    test/predicted_view_warp_test.cpp
    test/rigid_ransac_test.cpp
    test/sift_icp_test.cpp
    test/sift_matcher_test.cpp
    test/turntable_axis_refinement_test.cpp
    test/turntable_motion_test.cpp
  )
  target_compile_definitions(kinect3d_registration_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
  target_include_directories(kinect3d_registration_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include test)
  target_link_libraries(kinect3d_registration_test kinect3d_registration)
endif()
