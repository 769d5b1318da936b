#include "kinect3d_capture/depth_conversion.h"

#include <cmath>

#include <gtest/gtest.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

TEST(DepthConversion, MillimetresRoundTripAndZeroBecomesNaN) {
  cv::Mat mm(2, 3, CV_16UC1);
  mm.at<uint16_t>(0, 0) = 0;
  mm.at<uint16_t>(0, 1) = 800;
  mm.at<uint16_t>(0, 2) = 1234;
  mm.at<uint16_t>(1, 0) = 65535;
  mm.at<uint16_t>(1, 1) = 1;
  mm.at<uint16_t>(1, 2) = 4000;
  const cv::Mat m = depthFromUint16(mm);
  ASSERT_EQ(m.type(), CV_32FC1);
  EXPECT_TRUE(std::isnan(m.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), 0.8f);
  EXPECT_FLOAT_EQ(m.at<float>(0, 2), 1.234f);
  const cv::Mat back = depthToUint16(m);
  EXPECT_EQ(cv::norm(back, mm, cv::NORM_INF), 0.0);
}

TEST(DepthConversion, TumUnitsAreFiveThousandPerMetre) {
  cv::Mat raw(1, 1, CV_16UC1, cv::Scalar(5000));
  EXPECT_FLOAT_EQ(depthFromUint16(raw, 5000.0).at<float>(0, 0), 1.0f);
}

TEST(DepthConversion, FloatMetresInvalidValuesBecomeNaN) {
  cv::Mat f = (cv::Mat_<float>(1, 4) << 0.0f, -1.0f, INFINITY, 1.5f);
  const cv::Mat m = depthFromFloatMetres(f);
  EXPECT_TRUE(std::isnan(m.at<float>(0, 0)));
  EXPECT_TRUE(std::isnan(m.at<float>(0, 1)));
  EXPECT_TRUE(std::isnan(m.at<float>(0, 2)));
  EXPECT_FLOAT_EQ(m.at<float>(0, 3), 1.5f);
  // NaN and out-of-range metres become the invalid 0 in 16-bit.
  cv::Mat big = (cv::Mat_<float>(1, 2) << NAN, 70.0f);
  const cv::Mat mm = depthToUint16(big);
  EXPECT_EQ(mm.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(mm.at<uint16_t>(0, 1), 0);
}

TEST(DepthConversion, RejectsMultiChannelAndUnsupportedTypes) {
  EXPECT_THROW(depthToMetres(cv::Mat(2, 2, CV_16UC3)), InputError);
  EXPECT_THROW(depthToMetres(cv::Mat(2, 2, CV_64FC1)), InputError);
  EXPECT_THROW(depthToMetres(cv::Mat()), InputError);
}

TEST(DepthConversion, StoredEncodingsRoundTripInTheirOwnUnits) {
  // TUM's 5000 units per metre, not the millimetres depthToMetres assumes for 16-bit.
  const cv::Mat tum = (cv::Mat_<uint16_t>(1, 3) << 0, 5000, 7500);
  const cv::Mat metres = depthFromStored(tum, 5000.0);
  EXPECT_TRUE(std::isnan(metres.at<float>(0)));
  EXPECT_FLOAT_EQ(metres.at<float>(1), 1.0f);
  EXPECT_FLOAT_EQ(metres.at<float>(2), 1.5f);
  const cv::Mat back = depthToStored(metres, CV_16U, 5000.0);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(back != tum), 0);

  // Middlebury grey levels stay levels, and a filled value above 255 saturates instead of wrapping.
  const cv::Mat grey = (cv::Mat_<uint8_t>(1, 3) << 0, 40, 255);
  const cv::Mat levels = depthFromStored(grey, 1000.0);
  EXPECT_TRUE(std::isnan(levels.at<float>(0)));
  EXPECT_FLOAT_EQ(levels.at<float>(1), 40.0f);
  cv::Mat filled = levels.clone();
  filled.at<float>(0) = 300.0f;
  const cv::Mat grey_back = depthToStored(filled, CV_8U, 1000.0);
  ASSERT_EQ(grey_back.type(), CV_8UC1);
  EXPECT_EQ(grey_back.at<uint8_t>(0), 255);
  EXPECT_EQ(grey_back.at<uint8_t>(1), 40);

  const cv::Mat f = (cv::Mat_<float>(1, 2) << NAN, 0.75f);
  const cv::Mat f_back = depthToStored(depthFromStored(f, 1000.0), CV_32F, 1000.0);
  EXPECT_TRUE(std::isnan(f_back.at<float>(0)));
  EXPECT_FLOAT_EQ(f_back.at<float>(1), 0.75f);
  EXPECT_THROW(depthFromStored(cv::Mat(2, 2, CV_64FC1), 1000.0, "x.exr"), InputError);
  EXPECT_THROW(depthToStored(f, CV_64F, 1000.0), InputError);
}

TEST(DepthConversion, HoleFractionAndRange) {
  cv::Mat m = (cv::Mat_<float>(1, 4) << NAN, 0.5f, 2.0f, NAN);
  EXPECT_DOUBLE_EQ(holeFraction(m), 0.5);
  double lo, hi;
  depthRange(m, &lo, &hi);
  EXPECT_DOUBLE_EQ(lo, 0.5);
  EXPECT_DOUBLE_EQ(hi, 2.0);
  cv::Mat all_nan(2, 2, CV_32FC1, cv::Scalar(NAN));
  depthRange(all_nan, &lo, &hi);
  EXPECT_TRUE(std::isnan(lo));
  EXPECT_DOUBLE_EQ(holeFraction(all_nan), 1.0);
}

}  // namespace kinect3d
