#include "kinect3d_capture/openni2_device.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

namespace kinect3d {
namespace {

std::string inputErrorOf(RGBDDevice& device) {
  try {
    device.open();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError from " << device.description();
  return "";
}

std::vector<RGBDFrame> grabAll(RGBDDevice& device, size_t max_frames = 1000) {
  std::vector<RGBDFrame> frames;
  device.start();
  RGBDFrame frame;
  while (frames.size() < max_frames) {
    const GrabResult r = device.grab(&frame, 5.0);
    if (r == GrabResult::kEndOfStream) break;
    EXPECT_EQ(r, GrabResult::kFrame) << "a recording must not time out";
    if (r != GrabResult::kFrame) break;
    frames.push_back(frame);
  }
  return frames;
}

// Real Kinect v1 recordings: every frame decodes to a 640x480 registered frame whose depth came in mm
// and lies where a tabletop scene is (the Kinect sees 0.4 - 8 m).
void expectKinectRecording(const std::string& file, size_t expected_frames) {
  std::vector<std::string> warnings;
  OpenNI2Device device(kinect3d_test::sharedData(file));
  device.setWarningHandler([&](const std::string& w) { warnings.push_back(w); });
  device.open();
  EXPECT_FALSE(device.isLive());
  EXPECT_EQ(device.recordedFrames(), static_cast<int>(expected_frames));
  const CameraIntrinsics k = device.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_GT(k.fx, 450);
  EXPECT_LT(k.fx, 650);

  const std::vector<RGBDFrame> frames = grabAll(device);
  ASSERT_EQ(frames.size(), expected_frames);
  for (const RGBDFrame& f : frames) {
    ASSERT_NO_THROW(f.validate(file));
    EXPECT_EQ(f.rgb.cols, 640);
    EXPECT_EQ(f.rgb.rows, 480);
    EXPECT_EQ(f.depth.cols, 640);
    EXPECT_EQ(f.depth.rows, 480);
    std::vector<float> valid;
    bool whole_mm = true;
    for (int v = 0; v < f.depth.rows; ++v) {
      for (int u = 0; u < f.depth.cols; ++u) {
        const float z = f.depth.at<float>(v, u);
        if (std::isnan(z)) continue;
        valid.push_back(z);
        whole_mm &= std::fabs(z * 1000.0f - std::round(z * 1000.0f)) < 1e-2f;
      }
    }
    EXPECT_TRUE(whole_mm) << "depth of a DEPTH_1_MM stream must be whole millimetres";
    EXPECT_GT(valid.size(), f.depth.total() / 4) << "most of a Kinect frame has depth";
    std::sort(valid.begin(), valid.end());
    EXPECT_GE(valid.front(), 0.3f);
    EXPECT_LE(valid.back(), 10.0f);
    const float median = valid[valid.size() / 2];
    EXPECT_GT(median, 0.4f);
    EXPECT_LT(median, 8.0f);
    cv::Scalar mean, stddev;
    cv::meanStdDev(f.rgb, mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 10.0) << "colour decodes to an image, not a constant";
  }
  for (size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].stamp, frames[i - 1].stamp);
  RGBDFrame after;
  EXPECT_EQ(device.grab(&after, 1.0), GrabResult::kEndOfStream);
  device.stop();
}

}  // namespace

TEST(OpenNI2Device, DecodesKinectRecording12Frames) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_12frames.oni");
  expectKinectRecording("oni/kinect_v1_12frames.oni", 12);
}

TEST(OpenNI2Device, DecodesOlderKinectRecording4Frames) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_4frames.oni");
  expectKinectRecording("oni/kinect_v1_4frames.oni", 4);
}

TEST(OpenNI2Device, RealtimePlaybackDeliversEveryFrame) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_4frames.oni");
  DeviceOptions options;
  options.realtime = true;
  OpenNI2Device device(kinect3d_test::sharedData("oni/kinect_v1_4frames.oni"), options);
  device.setWarningHandler([](const std::string&) {});
  device.open();
  EXPECT_EQ(grabAll(device).size(), 4u);
}

TEST(OpenNI2Device, FileWithoutFramesIsAClearError) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/no_frames.oni");
  OpenNI2Device device(kinect3d_test::sharedData("oni/no_frames.oni"));
  const std::string message = inputErrorOf(device);
  EXPECT_NE(message.find("no_frames.oni"), std::string::npos) << message;
  EXPECT_NE(message.find("no frames"), std::string::npos) << message;
}

TEST(OpenNI2Device, MissingFileIsAClearError) {
  OpenNI2Device device("/nonexistent/recording.oni");
  const std::string message = inputErrorOf(device);
  EXPECT_NE(message.find("/nonexistent/recording.oni"), std::string::npos) << message;
  EXPECT_NE(message.find("no such"), std::string::npos) << message;
}

TEST(OpenNI2Device, UnknownUriNamesTheUri) {
  OpenNI2Device device("usb://no/such/device");
  const std::string message = inputErrorOf(device);
  EXPECT_NE(message.find("usb://no/such/device"), std::string::npos) << message;
}

TEST(OpenNI2Device, UnsupportedModeListsTheSupportedOnes) {
  KINECT3D_REQUIRE_SHARED_DATA("oni/kinect_v1_4frames.oni");
  DeviceOptions options;
  options.mode = DeviceMode::parse("1280x1024@15");
  OpenNI2Device device(kinect3d_test::sharedData("oni/kinect_v1_4frames.oni"), options);
  device.setWarningHandler([](const std::string&) {});
  const std::string message = inputErrorOf(device);
  EXPECT_NE(message.find("1280x1024@15"), std::string::npos) << message;
  EXPECT_NE(message.find("640x480@30"), std::string::npos) << message;
}

// OpenNI2's Dummy driver streams 320x240 colour + depth like a live device; it crashes when a stream
// is destroyed right after stop(), which the device works around (this test would segfault otherwise).
TEST(OpenNI2Device, StreamsFromTheDummyDriverAndStopsCleanly) {
  std::vector<std::string> warnings;
  {
    OpenNI2Device device("Dummy");
    device.setWarningHandler([&](const std::string& w) { warnings.push_back(w); });
    device.open();
    EXPECT_TRUE(device.isLive());
    EXPECT_EQ(device.intrinsics().width, 320);
    EXPECT_EQ(device.intrinsics().height, 240);
    device.start();
    for (int i = 0; i < 5; ++i) {
      RGBDFrame frame;
      ASSERT_EQ(device.grab(&frame, 2.0), GrabResult::kFrame);
      ASSERT_NO_THROW(frame.validate("Dummy"));
      EXPECT_EQ(frame.rgb.cols, 320);
      EXPECT_EQ(frame.depth.rows, 240);
      EXPECT_EQ(frame.view_id, static_cast<uint32_t>(i));
    }
    device.stop();
    device.stop();  // twice is harmless
  }
  // The default 640x480@30 is not offered by Dummy: said once, naming the mode used.
  const bool said = std::any_of(warnings.begin(), warnings.end(),
                                [](const std::string& w) { return w.find("320x240@30") != std::string::npos; });
  EXPECT_TRUE(said);
}

TEST(DeviceMode, ParsesAndRejects) {
  EXPECT_TRUE(DeviceMode::parse("").isDefault());
  EXPECT_EQ(DeviceMode::parse("640x480@30"), (DeviceMode{640, 480, 30}));
  EXPECT_EQ(DeviceMode::parse("320x240"), (DeviceMode{320, 240, 30}));
  EXPECT_THROW(DeviceMode::parse("640x"), InputError);
  EXPECT_THROW(DeviceMode::parse("640x480@30fps"), InputError);
}

}  // namespace kinect3d
