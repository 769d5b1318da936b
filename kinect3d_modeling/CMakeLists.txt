# kinect3d_modeling: the per-view pipeline, fusion, MLS (3.3.1), meshing + colour (3.3.2), model files, evaluation (3.4).
add_library(kinect3d_modeling
  src/model_builder.cpp
  src/model_evaluation.cpp
  src/mesh_repair.cpp
  src/model_writer.cpp
  src/reconstruction_pipeline.cpp
  src/tsdf_volume.cpp
  src/view_samples.cpp
  src/view_color_blender.cpp
  src/weighted_mls.cpp
)
# Sampling, TSDF integration and MLS run on both cores (OpenMP; the loops write disjoint voxels / views).
find_package(OpenMP REQUIRED)
target_include_directories(kinect3d_modeling PUBLIC include ${KINECT3D_STAGE_INCLUDES})
target_link_libraries(kinect3d_modeling PUBLIC kinect3d_registration kinect3d_denoise kinect3d_capture OpenMP::OpenMP_CXX
  ${PCL_SURFACE_LIBRARIES} ${PCL_IO_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES})
install(TARGETS kinect3d_modeling ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(kinect3d_modeling_test
    test/test_main.cpp
    test/mesh_repair_test.cpp
    test/model_builder_test.cpp
    test/model_evaluation_test.cpp
    test/model_writer_test.cpp
    test/reconstruction_pipeline_test.cpp
    test/tsdf_volume_test.cpp
    test/view_samples_test.cpp
    test/view_color_blender_test.cpp
    test/weighted_mls_test.cpp
  )
  target_compile_definitions(kinect3d_modeling_test PRIVATE KINECT3D_SHARED_DATA="${KINECT3D_SHARED_DATA}")
  target_include_directories(kinect3d_modeling_test PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_link_libraries(kinect3d_modeling_test kinect3d_modeling)
endif()
