#include "kinect3d_registration/depth_noise_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"

using kinect3d::DepthNoiseModel;

TEST(DepthNoiseModel, Kinect1AxialSigmaFollowsNguyenModel) {
  const auto m = DepthNoiseModel::kinect1();
  for (double z : {0.5, 0.8, 1.5, 3.0}) EXPECT_NEAR(m.axialSigma(z), 1.2e-3 + 1.9e-3 * (z - 0.4) * (z - 0.4), 1e-9);
}

TEST(DepthNoiseModel, Kinect2AxialSigmaFollowsQuadratic) {
  const auto m = DepthNoiseModel::kinect2();
  EXPECT_NEAR(m.axialSigma(2.0), (1.5 - 1.0 + 1.2) * 1e-3, 1e-9);
}

TEST(DepthNoiseModel, PointSigmaGrowsWithDepthAndAddsLateralError) {
  const auto m = DepthNoiseModel::kinect1();
  EXPECT_GT(m.pointSigma(0.8, 525), m.axialSigma(0.8));
  EXPECT_GT(m.pointSigma(1.6, 525), m.pointSigma(0.8, 525));
  EXPECT_NEAR(m.pairSigma(0.8, 0.8, 525), std::sqrt(2.0) * m.pointSigma(0.8, 525), 1e-12);
}

TEST(DepthNoiseModel, KeypointOnASlantedFaceIsLocalisedWorseAlongTheSurface) {
  const auto m = DepthNoiseModel::kinect1();
  const double z = 0.8, f = 525.0;
  const double axial = m.axialSigma(z), step = m.quantisation * z * z, lateral = z * m.pixel_sigma / f;
  const double base = axial * axial + step * step / 12.0;
  EXPECT_NEAR(m.pointSigma(z, f, 1.0), std::sqrt(base + 2.0 * lateral * lateral), 1e-12);
  // 60 degrees off the line of sight: the pixel's footprint is twice as long in the slant direction.
  EXPECT_NEAR(m.pointSigma(z, f, 0.5), std::sqrt(base + 5.0 * lateral * lateral), 1e-12);
  EXPECT_GT(m.pointSigma(z, f, 0.3), m.pointSigma(z, f, 0.5));
  // Grazing keypoints are clamped, not infinite.
  EXPECT_DOUBLE_EQ(m.pointSigma(z, f, 0.0), m.pointSigma(z, f, m.min_incidence));
  EXPECT_NEAR(m.pairSigma(z, z, f, 1.0, 0.5), std::hypot(m.pointSigma(z, f, 1.0), m.pointSigma(z, f, 0.5)), 1e-12);
}

TEST(DepthNoiseModel, CoarserKeypointScaleGrowsTheLateralErrorOnly) {
  const auto m = DepthNoiseModel::kinect1();
  const double z = 0.8, f = 525.0;
  const double axial = m.axialSigma(z), step = m.quantisation * z * z, lateral = z * m.pixel_sigma / f;
  const double base = axial * axial + step * step / 12.0;
  // A keypoint of scale 3 (two octaves up, in part): its lateral error is three times pixel_sigma.
  EXPECT_NEAR(m.pointSigma(z, f, 1.0, 3.0), std::sqrt(base + 2.0 * 9.0 * lateral * lateral), 1e-12);
  EXPECT_NEAR(m.pointSigma(z, f, 0.5, 3.0), std::sqrt(base + 5.0 * 9.0 * lateral * lateral), 1e-12);
  // Scales below 1 (Lowe's doubled octave) are no better located than a pixel.
  EXPECT_DOUBLE_EQ(m.pointSigma(z, f, 1.0, 0.5), m.pointSigma(z, f, 1.0, 1.0));
  EXPECT_NEAR(m.pairSigma(z, z, f, 1.0, 1.0, 1.0, 3.0), std::hypot(m.pointSigma(z, f), m.pointSigma(z, f, 1.0, 3.0)),
              1e-12);
}

TEST(DepthNoiseModel, UnknownSensorNameThrowsNamingIt) {
  EXPECT_NO_THROW(DepthNoiseModel::fromName("kinect2"));
  try {
    DepthNoiseModel::fromName("realsense");
    FAIL();
  } catch (const kinect3d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("realsense"), std::string::npos);
  }
}
