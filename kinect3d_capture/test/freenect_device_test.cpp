// Runs the real libfreenect code path against Debian's fake libfreenect (fakenect), which replays a
// libfreenect `record` dump named by FAKENECT_PATH.
#include "kinect3d_capture/freenect_device.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

#define REQUIRE_FAKENECT()                                                                                     \
  do {                                                                                                         \
    if (!fs::exists(FreenectDevice::kDebianFakenect)) {                                                        \
      GTEST_SKIP() << "fakenect not installed at " << FreenectDevice::kDebianFakenect << " (libfreenect-dev)"; \
    }                                                                                                          \
  } while (0)

std::vector<RGBDFrame> playRecording(const std::string& dir, const KinectV1Calibration& calibration,
                                     FreenectDevice** keep = nullptr) {
  setenv("FAKENECT_PATH", dir.c_str(), 1);
  FreenectDevice device(0, {}, calibration, FreenectDevice::kDebianFakenect);
  device.open();
  EXPECT_TRUE(device.isFakenect()) << device.libraryPath();
  EXPECT_FALSE(device.isLive());
  std::vector<RGBDFrame> frames;
  device.start();
  RGBDFrame frame;
  for (int i = 0; i < 100; ++i) {
    const GrabResult r = device.grab(&frame, 5.0);
    if (r == GrabResult::kEndOfStream) break;
    EXPECT_EQ(r, GrabResult::kFrame);
    if (r != GrabResult::kFrame) break;
    frames.push_back(frame);
  }
  EXPECT_EQ(device.grab(&frame, 1.0), GrabResult::kEndOfStream);
  device.stop();
  return frames;
}

/// Reads a fakenect PGM ("P5 640 480 65535\n" + little-endian 11-bit disparity).
cv::Mat readFakenectPgm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string header;
  std::getline(in, header);
  cv::Mat raw(480, 640, CV_16UC1);
  in.read(reinterpret_cast<char*>(raw.data), 640 * 480 * 2);
  EXPECT_TRUE(in.good()) << path;
  return raw;
}

/// Writes a fakenect recording: `count` pairs of depth (the given disparity) and colour frames.
void writeRecording(const std::string& dir, const cv::Mat& disparity, int count) {
  std::ofstream index(dir + "/INDEX.txt");
  double t = 1000.0;
  for (int i = 0; i < count; ++i) {
    char depth_name[64], rgb_name[64];
    std::snprintf(depth_name, sizeof(depth_name), "d-%.6f-%u.pgm", t, 1000u * i);
    std::snprintf(rgb_name, sizeof(rgb_name), "r-%.6f-%u.ppm", t + 0.01, 1000u * i + 500u);
    std::ofstream d(dir + "/" + depth_name, std::ios::binary);
    d << "P5 640 480 65535\n";
    d.write(reinterpret_cast<const char*>(disparity.data), 640 * 480 * 2);
    std::ofstream r(dir + "/" + rgb_name, std::ios::binary);
    r << "P6 640 480 255\n";
    cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(10 * i, 100, 200));
    r.write(reinterpret_cast<const char*>(rgb.data), 640 * 480 * 3);
    index << depth_name << "\n" << rgb_name << "\n";
    t += 1.0 / 30.0;
  }
}

/// Burrus' published Kinect v1 model, typed independently of the library: z = 1 / (3.3309495161 - 0.0030711016 d).
double burrusDepth(int d) { return 1.0 / (3.3309495161 - 0.0030711016 * d); }

}  // namespace

TEST(KinectV1Model, DisparityToMetresFollowsTheStandardModel) {
  const KinectV1Calibration c = KinectV1Calibration::defaults();
  cv::Mat raw(1, 6, CV_16UC1);
  raw.at<uint16_t>(0) = 500;
  raw.at<uint16_t>(1) = 800;
  raw.at<uint16_t>(2) = 1000;
  raw.at<uint16_t>(3) = 2047;  // no measurement
  raw.at<uint16_t>(4) = 1084;  // beyond the model's asymptote
  raw.at<uint16_t>(5) = 0;     // nearer than the Kinect measures
  const cv::Mat z = kinectDisparityToMetres(raw, c);
  EXPECT_FLOAT_EQ(z.at<float>(0), static_cast<float>(burrusDepth(500)));
  EXPECT_FLOAT_EQ(z.at<float>(1), static_cast<float>(burrusDepth(800)));
  EXPECT_FLOAT_EQ(z.at<float>(2), static_cast<float>(burrusDepth(1000)));
  EXPECT_NEAR(z.at<float>(0), 0.557, 0.001);  // a disparity of 500 is about half a metre
  EXPECT_TRUE(std::isnan(z.at<float>(3)));
  EXPECT_TRUE(std::isnan(z.at<float>(4)));
  EXPECT_TRUE(std::isnan(z.at<float>(5)));
}

TEST(FreenectDevice, ReplaysTheKinectcapRecordingRegisteredToColour) {
  REQUIRE_FAKENECT();
  KINECT3D_REQUIRE_SHARED_DATA("fakenect/kinectcap/INDEX.txt");
  const std::string dir = kinect3d_test::sharedData("fakenect/kinectcap");
  const KinectV1Calibration calibration = KinectV1Calibration::defaults();
  const std::vector<RGBDFrame> frames = playRecording(dir, calibration);
  // INDEX.txt holds 4 depth and 5 colour images in the order d r r d r d d r r: four pairs.
  ASSERT_EQ(frames.size(), 4u);
  for (const RGBDFrame& f : frames) {
    ASSERT_NO_THROW(f.validate("kinectcap"));
    EXPECT_EQ(f.rgb.size(), cv::Size(640, 480));
    EXPECT_EQ(f.intrinsics.fx, calibration.rgb.fx);
    int valid = 0;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const float z = f.depth.at<float>(v, u);
        if (std::isnan(z)) continue;
        ++valid;
        ASSERT_GE(z, 0.4f);
        ASSERT_LE(z, 10.0f);
      }
    }
    EXPECT_GT(valid, 640 * 480 / 4);
  }
  // The first pair is the first depth image of the dump, converted and registered to the colour camera:
  // not the depth camera's grid (Burrus' calibration shifts it by ~2 cm baseline and the focal change).
  const cv::Mat raw = readFakenectPgm(dir + "/d-1313194329.195837-3881455087.pgm");
  const cv::Mat unregistered = kinectDisparityToMetres(raw, calibration);
  const cv::Mat expected = registerDepthToColor(unregistered, calibration);
  int same = 0, differ_from_unregistered = 0, both = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float a = frames[0].depth.at<float>(v, u), b = expected.at<float>(v, u), c = unregistered.at<float>(v, u);
      if (std::isnan(a) && std::isnan(b)) continue;
      ++both;
      same += a == b;
      differ_from_unregistered += !(a == c);
    }
  }
  EXPECT_EQ(same, both);
  EXPECT_GT(differ_from_unregistered, both / 4);
}

TEST(FreenectDevice, GeneratedRecordingGivesExactDepths) {
  REQUIRE_FAKENECT();
  const std::string dir = kinect3d_test::scratchDir("fakenect_exact");
  // Disparity ramps 400..1039 along each row, a no-measurement stripe at rows 100-109.
  cv::Mat disparity(480, 640, CV_16UC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) disparity.at<uint16_t>(v, u) = (v >= 100 && v < 110) ? 2047 : 400 + u;
  }
  writeRecording(dir, disparity, 3);
  // Identity depth-to-colour calibration: registration maps every pixel onto itself, so each depth
  // is exactly the model's value for the recorded disparity.
  KinectV1Calibration identity = KinectV1Calibration::defaults();
  identity.rgb = identity.depth;
  identity.R.setIdentity();
  identity.T.setZero();
  const std::vector<RGBDFrame> frames = playRecording(dir, identity);
  ASSERT_EQ(frames.size(), 3u);
  for (const RGBDFrame& f : frames) {
    for (int v = 0; v < 480; v += 7) {
      for (int u = 0; u < 640; ++u) {
        const float z = f.depth.at<float>(v, u);
        if (v >= 100 && v < 110) {
          ASSERT_TRUE(std::isnan(z)) << u << "," << v;
        } else {
          ASSERT_FLOAT_EQ(z, static_cast<float>(burrusDepth(400 + u))) << u << "," << v;
        }
      }
    }
  }
  EXPECT_EQ(frames[2].rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(20, 100, 200));
}

TEST(FreenectDevice, RegistrationMovesATargetWhereTheCalibrationProjectsIt) {
  REQUIRE_FAKENECT();
  const std::string dir = kinect3d_test::scratchDir("fakenect_square");
  const int near_d = 500, far_d = 800;
  cv::Mat disparity(480, 640, CV_16UC1, cv::Scalar(far_d));
  const cv::Rect square(60, 60, 80, 80);  // off-centre, where the focal lengths differ most
  disparity(square).setTo(near_d);
  writeRecording(dir, disparity, 1);
  const KinectV1Calibration c = KinectV1Calibration::defaults();
  const std::vector<RGBDFrame> frames = playRecording(dir, c);
  ASSERT_EQ(frames.size(), 1u);
  const float z_near = static_cast<float>(burrusDepth(near_d));
  // Centroid of the near target in the registered image.
  double su = 0, sv = 0, sz = 0;
  int n = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const float z = frames[0].depth.at<float>(v, u);
      if (!std::isnan(z) && z < 0.5f * (z_near + burrusDepth(far_d))) su += u, sv += v, sz += z, ++n;
    }
  }
  ASSERT_GT(n, 0.8 * square.area());
  // Where the calibration says the target's centre lands: back-project with the depth camera, move
  // into the colour camera, project.
  const double uc = square.x + 0.5 * (square.width - 1), vc = square.y + 0.5 * (square.height - 1);
  const Eigen::Vector3d p_depth((uc - c.depth.cx) * z_near / c.depth.fx, (vc - c.depth.cy) * z_near / c.depth.fy,
                                z_near);
  const Eigen::Vector3d p_rgb = c.R * p_depth + c.T;
  const double u_expected = c.rgb.fx * p_rgb.x() / p_rgb.z() + c.rgb.cx;
  const double v_expected = c.rgb.fy * p_rgb.y() / p_rgb.z() + c.rgb.cy;
  EXPECT_NEAR(su / n, u_expected, 1.0);
  EXPECT_NEAR(sv / n, v_expected, 1.0);
  EXPECT_NEAR(sz / n, p_rgb.z(), 0.005);
  EXPECT_GT(std::fabs(u_expected - uc), 5.0) << "the test target must actually move";
}

TEST(FreenectDevice, MissingFakenectPathIsAnErrorNotAnExit) {
  REQUIRE_FAKENECT();
  unsetenv("FAKENECT_PATH");
  FreenectDevice device(0, {}, KinectV1Calibration::defaults(), FreenectDevice::kDebianFakenect);
  try {
    device.open();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FAKENECT_PATH"), std::string::npos) << e.what();
  }
}

TEST(FreenectDevice, RecordingWithAMissingFileIsAClearError) {
  REQUIRE_FAKENECT();
  const std::string dir = kinect3d_test::scratchDir("fakenect_broken");
  std::ofstream(dir + "/INDEX.txt") << "d-1.0-1.pgm\nr-1.1-2.ppm\n";
  setenv("FAKENECT_PATH", dir.c_str(), 1);
  FreenectDevice device(0, {}, KinectV1Calibration::defaults(), FreenectDevice::kDebianFakenect);
  try {
    device.open();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d-1.0-1.pgm"), std::string::npos) << e.what();
  }
}

TEST(FreenectDevice, UnloadableLibraryIsAClearError) {
  FreenectDevice device(0, {}, KinectV1Calibration::defaults(), "/nonexistent/libfreenect.so");
  EXPECT_THROW(device.open(), InputError);
}

TEST(KinectV1Calibration, CameraInfoYamlOverridesIntrinsics) {
  const std::string dir = kinect3d_test::scratchDir("kinect1_yaml");
  std::ofstream(dir + "/rgb.yaml") << "image_width: 640\nimage_height: 480\ncamera_name: rgb\n"
                                      "camera_matrix: {rows: 3, cols: 3, data: [520, 0, 320, 0, 521, 240, 0, 0, 1]}\n"
                                      "distortion_model: plumb_bob\n"
                                      "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";
  KinectV1Calibration c = KinectV1Calibration::defaults();
  c.overrideIntrinsics(dir + "/rgb.yaml", "");
  EXPECT_DOUBLE_EQ(c.rgb.fx, 520);
  EXPECT_DOUBLE_EQ(c.rgb.fy, 521);
  EXPECT_DOUBLE_EQ(c.depth.fx, KinectV1Calibration::defaults().depth.fx);
  std::ofstream(dir + "/small.yaml")
      << "image_width: 320\nimage_height: 240\n"
         "camera_matrix: {rows: 3, cols: 3, data: [260, 0, 160, 0, 260, 120, 0, 0, 1]}\n";
  EXPECT_THROW(c.overrideIntrinsics("", dir + "/small.yaml"), InputError);
}

}  // namespace kinect3d
