#include "kinect3d_modeling/model_writer.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

using namespace kinect3d;

namespace {

/// A model of two triangles over four coloured points.
BuiltModel smallModel() {
  BuiltModel model;
  model.smoothed.reset(new ViewCloud);
  for (int i = 0; i < 4; ++i) {
    ViewPoint p;
    p.x = static_cast<float>(i % 2) * 0.01f;
    p.y = static_cast<float>(i / 2) * 0.01f;
    p.z = 0.5f;
    p.r = 200, p.g = 10 * i, p.b = 30;
    model.smoothed->push_back(p);
  }
  model.fused = model.smoothed;
  pcl::toPCLPointCloud2(*model.smoothed, model.mesh.cloud);
  pcl::Vertices a, b;
  a.vertices = {0, 1, 2};
  b.vertices = {1, 3, 2};
  model.mesh.polygons = {a, b};
  return model;
}

}  // namespace

TEST(ModelWriter, WritesEachFormatAndTheMeshReadsBack) {
  const std::string dir = kinect3d_test::scratchDir("model_writer") + "/out";
  const auto paths = writeModel(smallModel(), dir, modelFormats());
  ASSERT_EQ(paths.size(), 4u);
  for (const auto& p : paths) EXPECT_GT(std::filesystem::file_size(p), 0u) << p;
  pcl::PolygonMesh mesh;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/model.ply", mesh), 0);
  EXPECT_EQ(mesh.polygons.size(), 2u);
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, 4u);
}

TEST(ModelWriter, UnknownFormatIsNamedAndNothingIsWritten) {
  const std::string dir = kinect3d_test::scratchDir("model_writer_bad") + "/out";
  try {
    writeModel(smallModel(), dir, {"ply", "stl"});
    FAIL() << "no error for format stl";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'stl'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/model.ply"));
}

TEST(ModelWriter, UnwritableFolderIsNamed) {
  const std::string file = kinect3d_test::scratchDir("model_writer_file") + "/not_a_folder";
  { std::ofstream(file) << "x"; }
  try {
    writeModel(smallModel(), file + "/out", {"ply"});
    FAIL() << "no error for a folder below a file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not_a_folder"), std::string::npos) << e.what();
  }
}
