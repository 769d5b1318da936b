#include "kinect3d_registration/depth_noise_model.h"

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

TEST(DepthNoiseModel, UnknownSensorNameThrowsNamingIt) {
  EXPECT_NO_THROW(DepthNoiseModel::fromName("kinect2"));
  try {
    DepthNoiseModel::fromName("realsense");
    FAIL();
  } catch (const kinect3d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("realsense"), std::string::npos);
  }
}
