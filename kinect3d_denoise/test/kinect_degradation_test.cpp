#include "kinect3d_denoise/kinect_degradation.h"

#include <cmath>

#include <gtest/gtest.h>

#include "nan_mask.h"

namespace kinect3d {
namespace {

// Middlebury-like disparity: background 60 grey levels, a nearer block (140) in columns 50..89.
cv::Mat scene() {
  cv::Mat d(100, 140, CV_32FC1, cv::Scalar(60.f));
  d(cv::Rect(50, 20, 40, 60)).setTo(140.f);
  return d;
}

int holesIn(const cv::Mat& depth, const cv::Rect& r) { return kinect3d_test::nanCount(depth(r)); }

TEST(KinectDegradation, ShadowsFallOnTheFarSideAwayFromTheProjector) {
  KinectDegradationParams p;
  p.random_hole_fraction = 0;
  p.blobs_per_megapixel = 0;
  p.edge_band_dropout = 0;
  p.noise_sigma = 0;
  cv::Mat out;
  KinectDegradation(p).compute(scene(), out);
  // Jump of 80 levels * 0.12 px/level ~ 10 px of shadow left of the block, on the background.
  EXPECT_GT(holesIn(out, cv::Rect(40, 25, 10, 50)), 300);
  EXPECT_EQ(holesIn(out, cv::Rect(50, 20, 40, 60)), 0);  // the block itself is intact
  EXPECT_EQ(holesIn(out, cv::Rect(90, 20, 20, 60)), 0);  // no shadow on the projector's side
  p.projector_side = -1;
  KinectDegradation(p).compute(scene(), out);
  EXPECT_GT(holesIn(out, cv::Rect(90, 25, 10, 50)), 300);
  EXPECT_EQ(holesIn(out, cv::Rect(30, 20, 20, 60)), 0);
}

TEST(KinectDegradation, DropOutsAtDiscontinuitiesAreOnTheFarSideOnly) {
  // Every band pixel dropped, no shadows, no random holes: the band is the 2 px of background
  // around the block on all four sides, and the block (the near side) keeps every pixel.
  KinectDegradationParams p;
  p.random_hole_fraction = 0;
  p.blobs_per_megapixel = 0;
  p.noise_sigma = 0;
  p.shadow_px_per_unit = 0;
  p.min_shadow_px = p.max_shadow_px = p.shadow_jitter_px = 0;
  p.edge_band_px = 1;
  p.edge_band_dropout = 1.0;
  cv::Mat out;
  KinectDegradation(p).compute(scene(), out);
  EXPECT_EQ(holesIn(out, cv::Rect(50, 20, 40, 60)), 0);   // the near side, up to its rim
  EXPECT_EQ(holesIn(out, cv::Rect(48, 20, 2, 60)), 120);  // far side: left, right, above, below
  EXPECT_EQ(holesIn(out, cv::Rect(90, 20, 2, 60)), 120);
  EXPECT_EQ(holesIn(out, cv::Rect(50, 18, 40, 2)), 80);
  EXPECT_EQ(holesIn(out, cv::Rect(50, 80, 40, 2)), 80);
  EXPECT_EQ(kinect3d_test::nanCount(out), 400);  // and nothing else
}

TEST(KinectDegradation, RandomHolesAreInFlatAreasAndTheSeedRepeats) {
  KinectDegradationParams p;
  p.edge_band_dropout = 0;
  p.shadow_px_per_unit = 0;
  p.min_shadow_px = 0;
  p.shadow_jitter_px = 0;
  p.random_hole_fraction = 0.05;
  p.blobs_per_megapixel = 2000;
  cv::Mat a, b, c;
  KinectDegradation(p).compute(scene(), a);
  KinectDegradation(p).compute(scene(), b);
  p.seed = 2;
  KinectDegradation(p).compute(scene(), c);
  EXPECT_GT(holesIn(a, cv::Rect(0, 0, 140, 100)), 200);
  EXPECT_EQ(cv::countNonZero((a != b) & (a == a)), 0);  // same seed, same output (NaN aside)
  EXPECT_EQ(holesIn(a, cv::Rect(0, 0, 140, 100)), holesIn(b, cv::Rect(0, 0, 140, 100)));
  EXPECT_NE(holesIn(a, cv::Rect(0, 0, 140, 100)), holesIn(c, cv::Rect(0, 0, 140, 100)));
  // Nothing within flat_margin_px of the block's outline.
  EXPECT_EQ(holesIn(a, cv::Rect(46, 16, 8, 68)), 0);
}

TEST(KinectDegradation, NoiseIsMildAndQuantised) {
  KinectDegradationParams p;
  p.random_hole_fraction = 0;
  p.blobs_per_megapixel = 0;
  p.edge_band_dropout = 0;
  p.noise_sigma = 1.0;
  cv::Mat out;
  const cv::Mat truth = scene();
  KinectDegradation(p).compute(truth, out);
  double sum_sq = 0;
  int n = 0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const float z = out.at<float>(v, u);
      if (std::isnan(z)) continue;
      ASSERT_FLOAT_EQ(z, std::round(z));
      sum_sq += std::pow(z - truth.at<float>(v, u), 2);
      ++n;
    }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 1.04, 0.15);  // sigma 1 plus rounding (1/12)
}

}  // namespace
}  // namespace kinect3d
