// `kinect3d record` and `kinect3d segment`, run as the user runs them (the built executable).
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "kinect3d_capture/green_screen_segmenter.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/run_cli.h"
#include "kinect3d_test/shared_data.h"

namespace fs = std::filesystem;

namespace kinect3d {

TEST(CliRecord, WritesEveryKthFrameOfAnOniRecording) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_12frames.oni");
  const std::string out = kinect3d_test::scratchDir("cli_record_oni") + "/views";
  const kinect3d_test::CliResult r =
      kinect3d_test::runCli("record --device openni2:" + kinect3d_test::sharedData("oni/kinect_v1_12frames.oni") +
                            " --out " + out + " --every 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4 views of 12 frames"), std::string::npos) << r.output;
  const ViewsFolder views(out);
  ASSERT_EQ(views.size(), 4u);
  EXPECT_EQ(views.intrinsics().width, 640);
  const RGBDFrame f = views.read(3);
  EXPECT_TRUE(f.hasColor());
  EXPECT_LT(holeFraction(f.depth), 0.75);
}

TEST(CliRecord, StopsAfterFramesFromTheSimDevice) {
  const std::string dir = kinect3d_test::scratchDir("cli_record_sim");
  ASSERT_EQ(kinect3d_test::runCli("simulate --out " + dir + "/scan --views 6").status, 0);
  const kinect3d_test::CliResult r =
      kinect3d_test::runCli("record --device sim:" + dir + "/scan --out " + dir + "/rec --frames 2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(ViewsFolder(dir + "/rec").size(), 2u);
}

TEST(CliRecord, FileWithoutFramesIsAClearError) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/no_frames.oni");
  const std::string out = kinect3d_test::scratchDir("cli_record_empty") + "/views";
  const kinect3d_test::CliResult r = kinect3d_test::runCli(
      "record --device openni2:" + kinect3d_test::sharedData("oni/no_frames.oni") + " --out " + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("no_frames.oni"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "nothing is written for a device that does not open";
}

TEST(CliRecord, UnknownBackendIsAClearError) {
  const kinect3d_test::CliResult r = kinect3d_test::runCli("record --device kinect9 --out /tmp/never");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("unknown backend 'kinect9'"), std::string::npos) << r.output;
}

TEST(CliSegment, MasksASimulatedScanLikeItsGroundTruth) {
  const std::string dir = kinect3d_test::scratchDir("cli_segment_sim");
  ASSERT_EQ(kinect3d_test::runCli("simulate --out " + dir + "/scan --object mug --views 4").status, 0);
  const kinect3d_test::CliResult r = kinect3d_test::runCli("segment " + dir + "/scan --out " + dir + "/seg");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("4 of 4 views segmented"), std::string::npos) << r.output;
  const ViewsFolder scan(dir + "/scan"), seg(dir + "/seg");
  ASSERT_EQ(seg.size(), 4u);
  EXPECT_TRUE(seg.hasPoses());
  EXPECT_FALSE(seg.referencePath().empty());
  for (size_t i = 0; i < seg.size(); ++i) {
    const RGBDFrame f = seg.read(i);
    ASSERT_TRUE(f.hasMask());
    const cv::Mat gt = readSingleChannelImage(dir + "/scan/gt_mask/" + scan.name(i) + ".png");
    EXPECT_GE(maskIoU(f.mask, gt), 0.95) << "view " << i;
    EXPECT_EQ(cv::countNonZero(f.depth == f.depth & f.mask == 0), 0) << "depth only inside the mask";
  }
}

TEST(CliSegment, FramesWithoutScreenExitNonZeroSayingSo) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_4frames.oni");
  const std::string dir = kinect3d_test::scratchDir("cli_segment_real");
  ASSERT_EQ(kinect3d_test::runCli("record --device openni2:" + kinect3d_test::sharedData("oni/kinect_v1_4frames.oni") +
                                  " --out " + dir + "/rec")
                .status,
            0);
  const kinect3d_test::CliResult r = kinect3d_test::runCli("segment " + dir + "/rec --out " + dir + "/seg");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("no background found"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 of 4 views segmented"), std::string::npos) << r.output;
}

}  // namespace kinect3d
