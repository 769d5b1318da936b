#include "kinect3d_capture/folder_playback_device.h"

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/shared_data.h"

namespace kinect3d {
namespace {

std::string writeFolder(const std::string& name, int views) {
  const std::string dir = kinect3d_test::scratchDir(name);
  const CameraIntrinsics k = CameraIntrinsics::kinect1().scaled(0.1);  // 64x48
  ViewsFolderWriter writer(dir, k);
  for (int i = 0; i < views; ++i) {
    RGBDFrame f;
    f.intrinsics = k;
    f.depth = cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.5f + 0.1f * i));
    f.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 200, 0));
    f.mask = cv::Mat::zeros(48, 64, CV_8UC1);
    f.mask(cv::Rect(10, 10, 20, 20)).setTo(255);
    f.view_id = i;
    writer.write(f);
  }
  return dir;
}

}  // namespace

TEST(FolderPlaybackDevice, SimStreamsEveryViewOnceWithoutGroundTruthMasks) {
  const std::string dir = writeFolder("sim_device", 3);
  auto device = createDevice("sim:" + dir);
  device->open();
  EXPECT_FALSE(device->isLive());
  EXPECT_EQ(device->intrinsics().width, 64);
  device->start();
  RGBDFrame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(device->grab(&f, 1.0), GrabResult::kFrame);
    EXPECT_EQ(f.view_id, static_cast<uint32_t>(i));
    EXPECT_FLOAT_EQ(f.depth.at<float>(0, 0), 0.5f + 0.1f * i);
    EXPECT_FALSE(f.hasMask()) << "ground-truth masks stay out unless asked for";
  }
  EXPECT_EQ(device->grab(&f, 1.0), GrabResult::kEndOfStream);
  EXPECT_EQ(device->grab(&f, 1.0), GrabResult::kEndOfStream);
  EXPECT_EQ(device->framesDelivered(), 3u);
}

TEST(FolderPlaybackDevice, IncludesMasksWhenAsked) {
  const std::string dir = writeFolder("sim_device_masks", 1);
  DeviceOptions options;
  options.include_masks = true;
  FolderPlaybackDevice device(dir, options, "dataset");
  RGBDFrame f;
  ASSERT_EQ(device.grab(&f, 1.0), GrabResult::kFrame);
  ASSERT_TRUE(f.hasMask());
  EXPECT_EQ(cv::countNonZero(f.mask), 400);
}

TEST(FolderPlaybackDevice, PacedPlaybackTimesOutBetweenFrames) {
  const std::string dir = writeFolder("sim_device_paced", 2);
  DeviceOptions options;
  options.realtime = true;
  options.rate = 0.5;  // one frame every 2 s
  FolderPlaybackDevice device(dir, options, "sim");
  device.start();
  RGBDFrame f;
  ASSERT_EQ(device.grab(&f, 0.05), GrabResult::kFrame);  // frame 0 is due at once
  EXPECT_EQ(device.grab(&f, 0.05), GrabResult::kTimeout);
}

TEST(FolderPlaybackDevice, MissingFolderIsAClearError) {
  FolderPlaybackDevice device("/nonexistent/views");
  try {
    device.open();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/views"), std::string::npos);
  }
}

TEST(CreateDevice, RejectsUnknownSpecifications) {
  EXPECT_THROW(createDevice("kinect2"), InputError);
  EXPECT_THROW(createDevice("sim"), InputError);
  EXPECT_THROW(createDevice("freenect:first"), InputError);
  EXPECT_NO_THROW(createDevice("openni2:Dummy"));
  EXPECT_NO_THROW(createDevice("freenect:1"));
}

}  // namespace kinect3d
