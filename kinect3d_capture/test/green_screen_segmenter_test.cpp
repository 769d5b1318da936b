#include "kinect3d_capture/green_screen_segmenter.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_test/shared_data.h"

namespace fs = std::filesystem;

namespace kinect3d {
namespace {

/// A green screen lit unevenly (brightness falling from 100% to 35% across the image, plus the
/// object's darker shadow beside it) with an object of several colours: red, grey, black, and a
/// green-free yellow part; a 2-px pinhole inside the object and a noise speck on the screen.
struct Scene {
  cv::Mat rgb;
  cv::Mat truth;  // 255 = object
};

Scene makeScene(const cv::Vec3b& screen = {30, 170, 60}) {
  const int w = 320, h = 240;
  Scene s;
  s.rgb.create(h, w, CV_8UC3);
  s.truth = cv::Mat::zeros(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      double light = 1.0 - 0.65 * u / (w - 1.0);
      if (u > 200 && u < 250 && v > 60 && v < 200) light *= 0.5;  // shadow of the object on the screen
      s.rgb.at<cv::Vec3b>(v, u) = screen * light;
    }
  }
  cv::ellipse(s.truth, {150, 120}, {55, 75}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!s.truth.at<uint8_t>(v, u)) continue;
      cv::Vec3b c = v < 80    ? cv::Vec3b(200, 40, 30)
                    : v < 120 ? cv::Vec3b(128, 128, 128)
                    : v < 160 ? cv::Vec3b(15, 15, 18)
                              : cv::Vec3b(220, 200, 40);
      s.rgb.at<cv::Vec3b>(v, u) = c;
    }
  }
  s.rgb(cv::Rect(150, 100, 2, 2)).setTo(screen);                // pinhole through the object
  s.rgb(cv::Rect(40, 30, 3, 3)).setTo(cv::Vec3b(200, 0, 200));  // speck on the screen
  return s;
}

RGBDFrame frameOf(const cv::Mat& rgb) {
  RGBDFrame f;
  f.rgb = rgb;
  f.depth = cv::Mat(rgb.size(), CV_32FC1, cv::Scalar(0.9f));
  f.intrinsics = CameraIntrinsics::kinect1().scaled(rgb.cols / 640.0);
  return f;
}

void expectNoBackground(const cv::Mat& rgb, const std::string& what) {
  for (bool auto_hue : {false, true}) {
    GreenScreenSegmenter::Parameters p;
    p.auto_hue = auto_hue;
    GreenScreenSegmenter segmenter(p);
    RGBDFrame out;
    const SegmentationResult r = segmenter.compute(frameOf(rgb), out);
    EXPECT_EQ(r.status, SegmentationStatus::kNoBackground) << what << " auto=" << auto_hue << ": " << r.message;
    EXPECT_NE(r.message.find("no background found"), std::string::npos) << r.message;
    EXPECT_FALSE(out.hasMask());
    EXPECT_EQ(cv::countNonZero(out.depth == out.depth), static_cast<int>(out.depth.total())) << "depth untouched";
  }
}

}  // namespace

TEST(GreenScreenSegmenter, ThresholdFunctionIgnoresIlluminationOfTheScreen) {
  GreenScreenSegmenter segmenter;
  EXPECT_FALSE(segmenter.isObject(120, 0.8, 1.0, 120));  // lit screen
  EXPECT_FALSE(segmenter.isObject(125, 0.8, 0.3, 120));  // screen in shadow: same h and s, lower v
  EXPECT_TRUE(segmenter.isObject(0, 0.8, 0.8, 120));     // red
  EXPECT_TRUE(segmenter.isObject(120, 0.1, 0.9, 120));   // greyish highlight: not saturated
  EXPECT_TRUE(segmenter.isObject(120, 0.5, 0.08, 120));  // too dark for its hue to mean anything
  EXPECT_TRUE(segmenter.isObject(60, 0.8, 0.8, 120));    // yellow: outside the hue band
}

TEST(GreenScreenSegmenter, SegmentsTheObjectUnderUnevenLight) {
  const Scene s = makeScene();
  GreenScreenSegmenter segmenter;
  RGBDFrame in = frameOf(s.rgb), out;
  const SegmentationResult r = segmenter.compute(in, out);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(maskIoU(out.mask, s.truth), 0.98);
  EXPECT_EQ(out.mask.at<uint8_t>(100, 150), 255) << "the pinhole is closed";
  EXPECT_EQ(out.mask.at<uint8_t>(31, 41), 0) << "the speck is not the largest component";
  EXPECT_EQ(out.mask.at<uint8_t>(120, 230), 0) << "the shadow on the screen is background";
  for (int v = 0; v < out.depth.rows; ++v) {
    for (int u = 0; u < out.depth.cols; ++u) {
      const float z = out.depth.at<float>(v, u);
      if (out.mask.at<uint8_t>(v, u)) {
        ASSERT_FLOAT_EQ(z, 0.9f);
      } else {
        ASSERT_TRUE(std::isnan(z));
      }
    }
  }
  ASSERT_FALSE(out.steps.empty());
  EXPECT_EQ(out.steps.back(), "segmentation");
  EXPECT_NEAR(r.background_hue, 120.0, 1e-9);
  EXPECT_FALSE(in.hasMask()) << "the input is not modified";
}

TEST(GreenScreenSegmenter, AutomaticModeFindsABlueScreen) {
  const Scene s = makeScene({20, 80, 200});  // hue ~ 226 deg
  GreenScreenSegmenter::Parameters p;
  p.auto_hue = true;
  GreenScreenSegmenter segmenter(p);
  double hue = 0, support = 0;
  ASSERT_TRUE(segmenter.estimateBackgroundHue(s.rgb, &hue, &support));
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(20, 80, 200)), px_f, hsv;
  px.convertTo(px_f, CV_32FC3, 1 / 255.0);
  cv::cvtColor(px_f, hsv, cv::COLOR_RGB2HSV);
  EXPECT_NEAR(hue, hsv.at<cv::Vec3f>(0, 0)[0], 3.0);
  EXPECT_GT(support, 0.9);
  cv::Mat mask;
  const SegmentationResult r = segmenter.computeMask(s.rgb, mask);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(maskIoU(mask, s.truth), 0.98);
  // With the default green hue the blue screen is not a background.
  EXPECT_EQ(GreenScreenSegmenter().computeMask(s.rgb, mask).status, SegmentationStatus::kNoBackground);
}

// The simulated capture set-up (object on a green turntable in front of a green screen, Kinect v1
// colour and depth noise): the mask matches the object's ground truth, turntable and screen excluded.
TEST(GreenScreenSegmenter, MatchesTheSimulatorsGroundTruthMasks) {
  for (const std::string object : {"box", "mug", "cylinder"}) {
    TurntableSimulatorParams params;
    params.views = 4;
    const TurntableSimulator simulator(makeBuiltinObject(object), params);
    for (size_t i = 0; i < simulator.size(); ++i) {
      const SimulatedView view = simulator.renderView(i);
      for (bool auto_hue : {false, true}) {
        GreenScreenSegmenter::Parameters p;
        p.auto_hue = auto_hue;
        RGBDFrame out;
        const SegmentationResult r = GreenScreenSegmenter(p).compute(view.frame, out);
        ASSERT_TRUE(r.ok()) << object << " view " << i << ": " << r.message;
        EXPECT_GE(maskIoU(out.mask, view.gt_mask), 0.95) << object << " view " << i << " auto=" << auto_hue;
      }
    }
  }
}

TEST(GreenScreenSegmenter, EmptyScreenHasNoObject) {
  const cv::Mat screen(120, 160, CV_8UC3, cv::Scalar(30, 170, 60));
  cv::Mat mask;
  const SegmentationResult r = GreenScreenSegmenter().computeMask(screen, mask);
  EXPECT_EQ(r.status, SegmentationStatus::kNoObject) << r.message;
  EXPECT_TRUE(mask.empty());
}

TEST(GreenScreenSegmenter, RealKinectFramesWithoutScreenSayNoBackground) {
  KINECT3D_REQUIRE_SHARED_DATA("kinect_frames/pcl_grabber");
  int seen = 0;
  for (const auto& entry : fs::directory_iterator(kinect3d_test::sharedData("kinect_frames/pcl_grabber"))) {
    const std::string name = entry.path().filename().string();
    if (name.find("_rgb.tiff") == std::string::npos) continue;
    expectNoBackground(readColorImage(entry.path().string()), name);
    ++seen;
  }
  EXPECT_EQ(seen, 3);
}

TEST(GreenScreenSegmenter, RealKinectCloudsWithoutScreenSayNoBackground) {
  KINECT3D_REQUIRE_SHARED_DATA("kinect_clouds");
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    pcl::PointCloud<pcl::PointXYZRGBA> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(kinect3d_test::sharedData(std::string("kinect_clouds/") + name), cloud), 0);
    ASSERT_TRUE(cloud.isOrganized());
    cv::Mat rgb(cloud.height, cloud.width, CV_8UC3);
    for (int v = 0; v < rgb.rows; ++v) {
      for (int u = 0; u < rgb.cols; ++u) {
        const auto& p = cloud.at(u, v);
        rgb.at<cv::Vec3b>(v, u) = {p.r, p.g, p.b};
      }
    }
    expectNoBackground(rgb, name);
  }
}

TEST(GreenScreenSegmenter, RejectsFramesWithoutColour) {
  RGBDFrame f;
  f.depth = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f));
  RGBDFrame out;
  EXPECT_THROW(GreenScreenSegmenter().compute(f, out), InputError);
}

TEST(MaskIoU, CountsOverlap) {
  cv::Mat a = cv::Mat::zeros(10, 10, CV_8UC1), b = a.clone();
  a(cv::Rect(0, 0, 4, 5)).setTo(255);
  b(cv::Rect(2, 0, 4, 5)).setTo(1);
  EXPECT_DOUBLE_EQ(maskIoU(a, b), 10.0 / 30.0);
  EXPECT_DOUBLE_EQ(maskIoU(cv::Mat::zeros(3, 3, CV_8UC1), cv::Mat::zeros(3, 3, CV_8UC1)), 1.0);
}

}  // namespace kinect3d
