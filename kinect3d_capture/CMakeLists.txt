# kinect3d_capture: frames, camera model, readers and writers, simulator, devices, segmentation.
add_library(kinect3d_capture
  src/camera_yaml.cpp
  src/depth_conversion.cpp
  src/image_io.cpp
  src/point_cloud.cpp
  src/rgbd_frame.cpp
  src/trajectory.cpp
  src/tum_dataset.cpp
  src/views_folder.cpp
  # turntable simulator
  src/triangle_mesh.cpp
  src/builtin_objects.cpp
  src/zbuffer_renderer.cpp
  src/depth_sensor_model.cpp
  src/turntable_simulator.cpp
)
target_include_directories(kinect3d_capture PUBLIC include ${KINECT3D_STAGE_INCLUDES})
target_link_libraries(kinect3d_capture PUBLIC ${OpenCV_LIBRARIES} ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} yaml-cpp)
install(TARGETS kinect3d_capture ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(kinect3d_capture_test
    test/test_main.cpp
    test/depth_conversion_test.cpp
    test/camera_intrinsics_test.cpp
    test/views_folder_test.cpp
    test/tum_dataset_test.cpp
  )
  target_compile_definitions(kinect3d_capture_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
  target_include_directories(kinect3d_capture_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_link_libraries(kinect3d_capture_test kinect3d_capture)
endif()

# ---- devices and green-screen segmentation ------------------------------------------------------
# OpenNI2 is linked; libfreenect is loaded at run time (dlopen) so the same binary also runs against
# Debian's fakenect, which lacks some exports: only its headers are needed here.
pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(LIBFREENECT REQUIRED libfreenect)
target_sources(kinect3d_capture PRIVATE
  src/rgbd_device.cpp
  src/openni2_device.cpp
  src/freenect_device.cpp
  src/folder_playback_device.cpp
  src/green_screen_segmenter.cpp
)
target_include_directories(kinect3d_capture PRIVATE ${LIBFREENECT_INCLUDE_DIRS})
target_link_libraries(kinect3d_capture PUBLIC PkgConfig::OPENNI2 opencv_rgbd ${CMAKE_DL_LIBS})
if(TARGET kinect3d_capture_test)
  target_sources(kinect3d_capture_test PRIVATE
    test/openni2_device_test.cpp
    test/freenect_device_test.cpp
    test/folder_playback_device_test.cpp
    test/green_screen_segmenter_test.cpp
  )
endif()

# ---- turntable simulator tests (own binary: they render, keep them apart from the fast unit tests) ----
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(kinect3d_turntable_simulator_test
    test/test_main.cpp
    test/triangle_mesh_test.cpp
    test/builtin_objects_test.cpp
    test/zbuffer_renderer_test.cpp
    test/depth_sensor_model_test.cpp
    test/turntable_simulator_test.cpp
  )
  target_compile_definitions(kinect3d_turntable_simulator_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
  target_include_directories(kinect3d_turntable_simulator_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_link_libraries(kinect3d_turntable_simulator_test kinect3d_capture ${PCL_KDTREE_LIBRARIES})
endif()
