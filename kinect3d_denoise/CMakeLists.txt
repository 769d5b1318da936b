# kinect3d_denoise: ROS-free stage library (see DESIGN.md section 1): clean depth edges and
# edge/colour-aware trilateral hole filling (thesis ch. 4), the baselines it is compared with,
# the Kinect-style degradation and the error measures of its benchmark.
add_library(kinect3d_denoise
  src/bicubic_hole_filler.cpp
  src/color_edge_detector.cpp
  src/depth_denoiser.cpp
  src/depth_edge_extractor.cpp
  src/depth_metrics.cpp
  src/depth_super_resolution.cpp
  src/guided_hole_filler.cpp
  src/homogeneous_region_denoiser.cpp
  src/joint_bilateral_hole_filler.cpp
  src/kinect_degradation.cpp
  src/median_hole_filler.cpp
  src/noisy_depth_edge_detector.cpp
  src/normalized_canny.cpp
  src/trilateral_hole_filler.cpp
  src/trilateral_kernel.cpp
)
# The hole filler counts known pixels with popcount; every x86-64 CPU since 2008 has the instruction.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/trilateral_hole_filler.cpp PROPERTIES COMPILE_OPTIONS "-mpopcnt")
endif()
target_include_directories(kinect3d_denoise PUBLIC include ${KINECT3D_STAGE_INCLUDES})
target_link_libraries(kinect3d_denoise PUBLIC kinect3d_capture ${OpenCV_LIBRARIES})
install(TARGETS kinect3d_denoise ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(kinect3d_denoise_test
    test/test_main.cpp
    test/bicubic_hole_filler_test.cpp
    test/color_edge_detector_test.cpp
    test/depth_denoiser_test.cpp
    test/depth_edge_extractor_test.cpp
    test/depth_metrics_test.cpp
    test/depth_super_resolution_test.cpp
    test/guided_hole_filler_test.cpp
    test/homogeneous_region_denoiser_test.cpp
    test/joint_bilateral_hole_filler_test.cpp
    test/kinect_degradation_test.cpp
    test/median_hole_filler_test.cpp
    test/noisy_depth_edge_detector_test.cpp
    test/normalized_canny_test.cpp
    test/trilateral_hole_filler_test.cpp
    test/trilateral_kernel_test.cpp
  )
  target_compile_definitions(kinect3d_denoise_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
  target_include_directories(kinect3d_denoise_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_link_libraries(kinect3d_denoise_test kinect3d_denoise)
endif()
