#include "kinect3d_denoise/trilateral_kernel.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace kinect3d {
namespace {

const float kNaN = std::nanf("");

TEST(TrilateralKernel, EdgeBlocksPixelsBeyondIt) {
  // Depth 1 left of a vertical edge at column 10, 2 right of it; p at (12, 10) is a hole.
  cv::Mat depth(21, 21, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(11, 21).setTo(2.f);
  depth.at<float>(10, 12) = kNaN;
  cv::Mat edges = cv::Mat::zeros(depth.size(), CV_8UC1);
  edges.col(10).setTo(255);
  TrilateralKernel kernel(TrilateralKernelParams(), 7);
  kernel.setImages(cv::Mat(), edges);
  float mean = 0;
  ASSERT_TRUE(kernel.weightedMean(depth, 12, 10, 7, TrilateralTerms::kAll, &mean));
  EXPECT_FLOAT_EQ(mean, 2.f);  // Eq. 4.9: nothing from across the edge
  ASSERT_TRUE(kernel.weightedMean(depth, 12, 10, 7, TrilateralTerms::kSpatialOnly, &mean));
  EXPECT_LT(mean, 2.f);  // without f_r the left side leaks in
}

TEST(TrilateralKernel, DiagonalEdgeIsNotSlippedThrough) {
  // An 8-connected diagonal edge u = v; left-below depth 1, right-above depth 2.
  cv::Mat depth(21, 21, CV_32FC1);
  cv::Mat edges = cv::Mat::zeros(depth.size(), CV_8UC1);
  for (int v = 0; v < 21; ++v)
    for (int u = 0; u < 21; ++u) depth.at<float>(v, u) = u > v ? 2.f : 1.f;
  for (int k = 0; k < 21; ++k) edges.at<uint8_t>(k, k) = 255;
  depth.at<float>(9, 11) = kNaN;  // p just above the diagonal
  TrilateralKernel kernel(TrilateralKernelParams(), 5);
  kernel.setImages(cv::Mat(), edges);
  float mean = 0;
  ASSERT_TRUE(kernel.weightedMean(depth, 11, 9, 5, TrilateralTerms::kAll, &mean));
  EXPECT_FLOAT_EQ(mean, 2.f);
}

TEST(TrilateralKernel, ColourKernelKeepsSimilarColoursOnly) {
  cv::Mat depth(11, 11, CV_32FC1, cv::Scalar(1.f));
  cv::Mat rgb(11, 11, CV_8UC3, cv::Scalar(200, 0, 0));
  depth.rowRange(0, 5).setTo(3.f);
  rgb.rowRange(0, 5).setTo(cv::Scalar(0, 0, 200));  // other colour, other depth, no edge between
  depth.at<float>(5, 5) = kNaN;                     // p has the lower rows' colour
  TrilateralKernel kernel(TrilateralKernelParams(), 3);
  kernel.setImages(rgb, cv::Mat());
  float mean = 0;
  ASSERT_TRUE(kernel.weightedMean(depth, 5, 5, 3, TrilateralTerms::kAll, &mean));
  EXPECT_FLOAT_EQ(mean, 1.f);  // Eq. 4.10
}

TEST(TrilateralKernel, SurrogatePicksTheNeighbourOfClosestColour) {
  // p on a vertical edge at column 5: left neighbours red, right neighbours blue, p bluish.
  cv::Mat rgb(11, 11, CV_8UC3, cv::Scalar(220, 20, 20));
  rgb.colRange(6, 11).setTo(cv::Scalar(20, 20, 220));
  rgb.at<cv::Vec3b>(5, 5) = cv::Vec3b(60, 20, 180);
  cv::Mat edges = cv::Mat::zeros(rgb.size(), CV_8UC1);
  edges.col(5).setTo(255);
  TrilateralKernel kernel(TrilateralKernelParams(), 3);
  kernel.setImages(rgb, edges);
  const cv::Point s = kernel.surrogate(5, 5);  // Eq. 4.11
  EXPECT_EQ(s.x, 6);
  EXPECT_EQ(kernel.surrogate(2, 2), cv::Point(2, 2));  // not an edge pixel: itself

  // ... and filling p (a hole on the edge) takes the blue side's depth.
  cv::Mat depth(11, 11, CV_32FC1, cv::Scalar(1.f));
  depth.colRange(6, 11).setTo(4.f);
  depth.at<float>(5, 5) = kNaN;
  float mean = 0;
  ASSERT_TRUE(kernel.weightedMean(depth, 5, 5, 3, TrilateralTerms::kNoColor, &mean));
  EXPECT_FLOAT_EQ(mean, 4.f);
}

TEST(TrilateralKernel, SpatialWeightIsGaussianInDistance) {
  // Two known pixels at distances 1 and 2 from p: mean = (w1 z1 + w2 z2) / (w1 + w2), sigma_d = 1.
  cv::Mat depth(9, 9, CV_32FC1, cv::Scalar(kNaN));
  depth.at<float>(4, 5) = 1.f;
  depth.at<float>(4, 2) = 3.f;
  TrilateralKernelParams params;
  params.truncation = 1e9;  // exact
  TrilateralKernel kernel(params, 3);
  kernel.setImages(cv::Mat(), cv::Mat());
  float mean = 0;
  ASSERT_TRUE(kernel.weightedMean(depth, 4, 4, 3, TrilateralTerms::kAll, &mean));
  const double w1 = std::exp(-0.5), w2 = std::exp(-2.0);
  EXPECT_NEAR(mean, (w1 * 1 + w2 * 3) / (w1 + w2), 1e-6);
  EXPECT_FALSE(kernel.weightedMean(cv::Mat(9, 9, CV_32FC1, cv::Scalar(kNaN)), 4, 4, 3, TrilateralTerms::kAll, &mean));
}

// A random scene: depth with holes, random colours in two palettes, a sprinkling of edge pixels.
void randomScene(int size, cv::Mat* depth, cv::Mat* rgb, cv::Mat* edges) {
  cv::RNG rng(11);
  *depth = cv::Mat(size, size, CV_32FC1);
  *rgb = cv::Mat(size, size, CV_8UC3);
  *edges = cv::Mat::zeros(size, size, CV_8UC1);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      depth->at<float>(v, u) = rng.uniform(0.f, 1.f) < 0.2f ? kNaN : 1.f + 0.01f * u + rng.uniform(0.f, 0.1f);
      const int base = u < size / 2 ? 40 : 160;
      rgb->at<cv::Vec3b>(v, u) = cv::Vec3b(base + rng.uniform(0, 40), base + rng.uniform(0, 40), base);
      if (rng.uniform(0.f, 1.f) < 0.15f) edges->at<uint8_t>(v, u) = 255;
    }
}

TEST(TrilateralKernel, AllElseNoColorIsAllThenNoColorInOneSweep) {
  cv::Mat depth, rgb, edges;
  randomScene(40, &depth, &rgb, &edges);
  TrilateralKernel kernel(TrilateralKernelParams(), 7);
  kernel.setImages(rgb, edges);
  int fallbacks = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      for (int r : {1, 3, 7}) {
        float all = 0, no_color = 0, both = 0;
        const bool has_all = kernel.weightedMean(depth, u, v, r, TrilateralTerms::kAll, &all);
        const bool has_no_color = kernel.weightedMean(depth, u, v, r, TrilateralTerms::kNoColor, &no_color);
        const bool has_both = kernel.weightedMean(depth, u, v, r, TrilateralTerms::kAllElseNoColor, &both);
        ASSERT_EQ(has_both, has_all || has_no_color) << u << ", " << v << ", r " << r;
        if (has_all)
          ASSERT_EQ(both, all) << u << ", " << v << ", r " << r;
        else if (has_no_color)
          ASSERT_EQ(both, no_color) << u << ", " << v << ", r " << r;
        fallbacks += !has_all && has_no_color;
      }
  EXPECT_GT(fallbacks, 0);  // the scene exercises the fallback
}

TEST(TrilateralKernel, RowOf3x3MeansEqualsThePerPixelMean) {
  cv::Mat depth, rgb, edges;
  randomScene(30, &depth, &rgb, &edges);
  for (bool with_color : {true, false}) {
    TrilateralKernel kernel(TrilateralKernelParams(), 1);
    kernel.setImages(with_color ? rgb : cv::Mat(), edges);
    for (int v = 0; v < depth.rows; ++v) {
      std::vector<float> row(depth.cols, -1.f);
      kernel.weightedMeanRow3x3(depth, v, row.data());
      for (int u = 0; u < depth.cols; ++u) {
        if (std::isnan(depth.at<float>(v, u))) {
          EXPECT_EQ(row[u], -1.f);  // holes untouched
          continue;
        }
        float mean = 0;
        ASSERT_TRUE(kernel.weightedMean(depth, u, v, 1, TrilateralTerms::kAll, &mean));
        ASSERT_EQ(row[u], mean) << u << ", " << v;  // bit for bit
      }
    }
  }
}

}  // namespace
}  // namespace kinect3d
