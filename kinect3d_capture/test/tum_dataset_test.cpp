#include "kinect3d_capture/tum_dataset.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/shared_data.h"

namespace fs = std::filesystem;

namespace kinect3d {

// Builds a TUM folder from the real TUM frames in ../shared/data/tum_frames, with timestamps of
// our own so the association is exercised: depth 0.010 s after rgb pairs, 0.5 s does not.
TEST(TumDataset, AssociatesByTimestampAndScalesDepthByFiveThousand) {
  KINECT3D_REQUIRE_SHARED_DATA("tum_frames/fr1_desk_a_depth.png");
  const std::string dir = kinect3d_test::scratchDir("tum_good");
  fs::create_directories(dir + "/rgb");
  fs::create_directories(dir + "/depth");
  for (const char* f : {"a", "b"}) {
    fs::copy_file(kinect3d_test::sharedData(std::string("tum_frames/fr1_desk_") + f + "_color.png"),
                  dir + "/rgb/" + f + ".png");
    fs::copy_file(kinect3d_test::sharedData(std::string("tum_frames/fr1_desk_") + f + "_depth.png"),
                  dir + "/depth/" + f + ".png");
  }
  std::ofstream(dir + "/rgb.txt") << "# color images\n100.000 rgb/a.png\n101.000 rgb/b.png\n";
  std::ofstream(dir + "/depth.txt") << "# depth images\n100.010 depth/a.png\n101.500 depth/b.png\n";
  std::ofstream(dir + "/groundtruth.txt") << "# tx ty tz qx qy qz qw\n100.005 1 2 3 0 0 0 1\n";
  auto source = openFrameFolder(dir);
  ASSERT_EQ(source->kind(), "TUM RGB-D folder");
  ASSERT_EQ(source->size(), 1u);  // b is 0.5 s off and not associated
  const RGBDFrame f = source->read(0);
  const cv::Mat raw = cv::imread(dir + "/depth/a.png", cv::IMREAD_ANYDEPTH);
  int checked = 0;
  for (int v = 0; v < raw.rows; v += 37) {
    for (int u = 0; u < raw.cols; u += 41) {
      const uint16_t d = raw.at<uint16_t>(v, u);
      if (d == 0) {
        EXPECT_TRUE(std::isnan(f.depth.at<float>(v, u)));
      } else {
        EXPECT_NEAR(f.depth.at<float>(v, u), d / 5000.0, 1e-6);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 20);
  ASSERT_TRUE(source->groundTruth(0).has_value());
  EXPECT_DOUBLE_EQ(source->groundTruth(0)->translation().z(), 3.0);
  EXPECT_EQ(f.rgb.size(), f.depth.size());
}

TEST(TumDataset, MissingDepthListAndMalformedLineAreNamed) {
  const std::string dir = kinect3d_test::scratchDir("tum_bad");
  std::ofstream(dir + "/rgb.txt") << "1.0 rgb/a.png\n";
  try {
    TumDataset d(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.txt"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/depth.txt") << "garbage\n";
  try {
    TumDataset d(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.txt:1"), std::string::npos) << e.what();
  }
}

TEST(FrameFolder, NeitherFormatIsRejected) {
  const std::string dir = kinect3d_test::scratchDir("neither");
  EXPECT_THROW(openFrameFolder(dir), InputError);
  EXPECT_THROW(openFrameFolder(dir + "/nope"), InputError);
}

}  // namespace kinect3d
