#include "kinect3d_capture/builtin_objects.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace {

TEST(BuiltinObjects, StandOnTheirBaseFinelyTessellatedAndTextured) {
  for (const auto& name : kinect3d::builtinObjectNames()) {
    const kinect3d::TriangleMesh m = kinect3d::makeBuiltinObject(name);
    Eigen::Vector3f lo, hi;
    m.bounds(&lo, &hi);
    EXPECT_NEAR(lo.z(), 0.0f, 1e-6) << name;
    if (name != "mug") {  // the handle makes the mug lopsided
      EXPECT_NEAR(lo.x() + hi.x(), 0.0f, 1e-3) << name;
    }
    EXPECT_LE(m.maxEdgeLength(), 0.0075f) << name;  // 5 mm grid, its diagonals 7.1 mm
    EXPECT_EQ(m.hasTexture(), name != "plain-cylinder") << name;
    EXPECT_EQ(m.plain, name == "plain-cylinder") << name;
  }
  Eigen::Vector3f lo, hi;
  kinect3d::makeBiscuitBox().bounds(&lo, &hi);
  EXPECT_TRUE((hi - lo).isApprox(Eigen::Vector3f(0.16f, 0.06f, 0.22f), 1e-5));
  EXPECT_THROW(kinect3d::makeBuiltinObject("teapot"), kinect3d::InputError);
}

TEST(BuiltinObjects, ProceduralPrintIsSeededAndHasNoGreen) {
  const cv::Mat a = kinect3d::makeProceduralPrint(256, 4), b = kinect3d::makeProceduralPrint(256, 4);
  const cv::Mat c = kinect3d::makeProceduralPrint(256, 5);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  cv::Mat hsv;
  cv::cvtColor(a, hsv, cv::COLOR_RGB2HSV);
  int green = 0;
  for (int v = 0; v < hsv.rows; ++v) {
    for (int u = 0; u < hsv.cols; ++u) {
      const cv::Vec3b h = hsv.at<cv::Vec3b>(v, u);
      green += h[0] > 40 && h[0] < 85 && h[1] > 80;
    }
  }
  EXPECT_LT(green, 0.002 * hsv.total());
}

TEST(BuiltinObjects, ProceduralTextureOnlyWhereTheMeshHasNoColour) {
  kinect3d::TriangleMesh bare = kinect3d::makePlainCylinder();
  bare.plain = false;
  kinect3d::applyProceduralTexture(&bare, 1);
  EXPECT_TRUE(bare.hasTexture());
  kinect3d::TriangleMesh plain = kinect3d::makePlainCylinder();
  kinect3d::applyProceduralTexture(&plain, 1);
  EXPECT_FALSE(plain.hasTexture());
  kinect3d::TriangleMesh coloured = kinect3d::makePlainCylinder();
  coloured.plain = false;
  coloured.vertex_colors.assign(coloured.vertices.size(), Eigen::Vector3f::Ones());
  kinect3d::applyProceduralTexture(&coloured, 1);
  EXPECT_FALSE(coloured.hasTexture());
}

}  // namespace
