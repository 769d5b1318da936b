#include "kinect3d_denoise/depth_super_resolution.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

const SuperResolutionMethod kAllMethods[] = {SuperResolutionMethod::kEdgeAwareWls, SuperResolutionMethod::kBicubic,
                                             SuperResolutionMethod::kJointBilateral,
                                             SuperResolutionMethod::kGuidedFilter};

/// The Middlebury protocol of the benchmark: the low-resolution depth is the high-resolution truth
/// area-averaged by `factor` plus Gaussian noise (so pixels straddling a boundary hold a mix of both sides).
cv::Mat degrade(const cv::Mat& truth_hr, int factor, double noise_sigma, uint64_t seed) {
  cv::Mat lr;
  cv::resize(truth_hr, lr, cv::Size(truth_hr.cols / factor, truth_hr.rows / factor), 0, 0, cv::INTER_AREA);
  cv::Mat noise(lr.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
  return lr + noise;
}

/// Clean depth edges of the low-resolution pair, as the pipeline computes them before super-resolution.
cv::Mat depthEdges(const cv::Mat& rgb_hr, const cv::Mat& depth_lr) {
  return superResolutionEdges(rgb_hr, depth_lr, DepthEdgeParams());
}

/// Textured colour: blocks of random colours around a base colour, so texture edges are everywhere.
cv::Mat texturedColor(cv::Size size, int block, cv::Vec3b base, int amplitude, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat rgb(size, CV_8UC3);
  for (int by = 0; by < size.height; by += block)
    for (int bx = 0; bx < size.width; bx += block) {
      cv::Vec3b c;
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(base[k] + rng.uniform(-amplitude, amplitude + 1));
      rgb(cv::Rect(bx, by, block, block) & cv::Rect(0, 0, size.width, size.height)).setTo(c);
    }
  return rgb;
}

class StepEdge : public ::testing::TestWithParam<int> {};

// A vertical depth step 1.0 m | 1.5 m at a high-resolution column inside a low-resolution pixel (so that
// pixel holds a mixed value), with 2 mm noise: the edge-aware method must put every output pixel on one
// side or the other, at the colour boundary; bicubic on the same input gives intermediate depths.
TEST_P(StepEdge, DepthSuperResolution_KeepsStepEdgeSharp) {
  const int f = GetParam();
  const cv::Size hr(48 * f, 32 * f);
  const int step_col = 24 * f + f / 2;  // inside low-resolution pixel 24
  cv::Mat truth(hr, CV_32F, cv::Scalar(1.0f));
  truth.colRange(step_col, hr.width).setTo(1.5f);
  cv::Mat rgb(hr, CV_8UC3, cv::Scalar(150, 60, 40));
  rgb.colRange(step_col, hr.width).setTo(cv::Scalar(60, 110, 170));
  const cv::Mat depth_lr = degrade(truth, f, 0.002, 7);
  const cv::Mat edges = depthEdges(rgb, depth_lr);
  ASSERT_GT(cv::countNonZero(edges), 0) << "the edge extractor found no edge on the step";

  DepthSuperResolutionParams params;
  params.factor = f;
  cv::Mat out;
  DepthSuperResolution(params).compute(rgb, depth_lr, edges, out);
  ASSERT_EQ(out.size(), hr);
  int intermediate = 0, wrong_side = 0;
  for (int y = 0; y < hr.height; ++y)
    for (int x = 0; x < hr.width; ++x) {
      const float z = out.at<float>(y, x);
      ASSERT_TRUE(std::isfinite(z));
      if (z > 1.05f && z < 1.45f) ++intermediate;
      if (std::abs(z - truth.at<float>(y, x)) > 0.25f) ++wrong_side;
    }
  EXPECT_EQ(intermediate, 0) << "pixels between the two sides of the step";
  EXPECT_EQ(wrong_side, 0) << "pixels on the wrong side of the colour boundary";

  params.method = SuperResolutionMethod::kBicubic;
  DepthSuperResolution(params).compute(rgb, depth_lr, edges, out);
  const cv::Mat bicubic_intermediate = (out > 1.05f) & (out < 1.45f);
  EXPECT_GT(cv::countNonZero(bicubic_intermediate), hr.height) << "the input does not exercise the edge";
}

// The pipeline's case: a low-resolution frame whose colour is upsampled bicubic too, so the colour edge is
// blurred over the same pixels as the depth edge; the depth step must still come out a step.
TEST_P(StepEdge, DepthSuperResolution_KeepsStepSharpWithUpsampledColour) {
  const int f = GetParam();
  RGBDFrame lr;
  lr.intrinsics = CameraIntrinsics::kinect1().scaled(0.1);  // 64 x 48
  lr.depth = cv::Mat(lr.intrinsics.height, lr.intrinsics.width, CV_32F, cv::Scalar(1.0f));
  lr.depth.colRange(32, lr.depth.cols).setTo(1.5f);
  cv::Mat noise(lr.depth.size(), CV_32F);
  cv::RNG(3).fill(noise, cv::RNG::NORMAL, 0.0, 0.002);
  lr.depth += noise;
  lr.rgb = cv::Mat(lr.depth.size(), CV_8UC3, cv::Scalar(100, 100, 100));
  lr.rgb.colRange(32, lr.rgb.cols).setTo(cv::Scalar(200, 200, 200));
  DepthSuperResolutionParams params;
  params.factor = f;
  RGBDFrame hr;
  DepthSuperResolution(params).compute(lr, depthEdges(lr.rgb, lr.depth), hr);
  const cv::Mat intermediate = (hr.depth > 1.05f) & (hr.depth < 1.45f);
  EXPECT_EQ(cv::countNonZero(intermediate), 0) << "pixels between the two sides of the step";
  const cv::Mat wrong_left = hr.depth.colRange(0, 32 * f) > 1.25f,
                wrong_right = hr.depth.colRange(32 * f, hr.width()) < 1.25f;
  EXPECT_EQ(cv::countNonZero(wrong_left) + cv::countNonZero(wrong_right), 0) << "the step moved";
}

INSTANTIATE_TEST_SUITE_P(Factors, StepEdge, ::testing::Values(2, 4));

// A slanted plane with 3 mm noise, under a flat and under a textured colour image: the output must be
// the plane, denoised (not terraced by the first-order prior, and without the colour texture copied
// into it). Texture edges cut the colour-guided smoothing, so less noise is removed there.
TEST(DepthSuperResolution, KeepsPlaneWithinNoise) {
  const int f = 2;
  const cv::Size hr(160, 120);
  cv::Mat truth(hr, CV_32F);
  for (int y = 0; y < hr.height; ++y)
    for (int x = 0; x < hr.width; ++x) truth.at<float>(y, x) = 1.0f + 0.0015f * x + 0.0008f * y;
  const double sigma = 0.003;
  const cv::Mat depth_lr = degrade(truth, f, sigma, 11);
  const cv::Rect inner(8, 8, hr.width - 16, hr.height - 16);  // every smoother is one-sided at the border
  struct Case {
    const char* name;
    cv::Mat rgb;
    double max_rms, max_abs;  // in units of sigma
  };
  // Bicubic on this input: rms ~0.85 sigma, max ~3.4 sigma.
  const Case cases[] = {{"flat colour", cv::Mat(hr, CV_8UC3, cv::Scalar(120, 120, 120)), 0.25, 1.0},
                        {"textured colour", texturedColor(hr, 10, cv::Vec3b(120, 120, 120), 30, 3), 0.6, 3.0}};
  for (const Case& c : cases) {
    DepthSuperResolutionParams params;
    params.factor = f;
    cv::Mat out;
    DepthSuperResolution(params).compute(c.rgb, depth_lr, depthEdges(c.rgb, depth_lr), out);
    const cv::Mat error = out(inner) - truth(inner);
    cv::Scalar mean, stddev;
    cv::meanStdDev(error, mean, stddev);
    double max_error = 0.0;
    cv::minMaxLoc(cv::abs(error), nullptr, &max_error);
    const double rms = std::sqrt(mean[0] * mean[0] + stddev[0] * stddev[0]);
    EXPECT_LT(rms, c.max_rms * sigma) << c.name << ": the plane is not denoised (input noise sigma " << sigma << ")";
    EXPECT_LT(max_error, c.max_abs * sigma) << c.name << ": the plane is not a plane (terraces or copied texture)";

    params.method = SuperResolutionMethod::kBicubic;
    DepthSuperResolution(params).compute(c.rgb, depth_lr, cv::Mat(), out);
    cv::meanStdDev(out(inner) - truth(inner), mean, stddev);
    EXPECT_GT(stddev[0], 0.7 * sigma) << "the input noise is too weak to tell a smoother from a copy";
  }
}

// Intrinsics scaling (pixel-centre convention) agrees with where the upsampled depth puts things: a 3D
// point projects to corresponding places at both resolutions, and a 3D plane seen at low resolution
// back-projects from the high-resolution frame onto the same plane.
TEST(DepthSuperResolution, ScaledIntrinsicsRoundTripWithBackProjection) {
  const CameraIntrinsics k = CameraIntrinsics::kinect1();
  for (int f : {2, 4}) {
    const CameraIntrinsics kf = k.scaled(f);
    EXPECT_EQ(kf.width, k.width * f);
    EXPECT_EQ(kf.height, k.height * f);
    for (const Eigen::Vector3f& p :
         {Eigen::Vector3f(0.1f, -0.2f, 0.9f), Eigen::Vector3f(-0.3f, 0.25f, 1.7f), Eigen::Vector3f(0, 0, 1)}) {
      const Eigen::Vector2f uv = k.project(p), uv_f = kf.project(p);
      EXPECT_NEAR(uv_f.x(), (uv.x() + 0.5f) * f - 0.5f, 1e-3f);
      EXPECT_NEAR(uv_f.y(), (uv.y() + 0.5f) * f - 0.5f, 1e-3f);
      EXPECT_LT((kf.backProject(uv_f.x(), uv_f.y(), p.z()) - p).norm(), 1e-5f);
      EXPECT_LT((k.backProject(uv.x(), uv.y(), p.z()) - p).norm(), 1e-5f);
    }
    const CameraIntrinsics back = kf.scaled(1.0 / f);
    EXPECT_NEAR(back.cx, k.cx, 1e-9);
    EXPECT_NEAR(back.fy, k.fy, 1e-9);
  }

  // A tilted plane n.p = d rendered into a small low-resolution frame (no noise, a flat colour).
  CameraIntrinsics k_lr = CameraIntrinsics::kinect1().scaled(0.125);  // 80 x 60
  const Eigen::Vector3f n = Eigen::Vector3f(0.3f, -0.2f, -1.0f).normalized();
  const float d = n.dot(Eigen::Vector3f(0, 0, 1.2f));
  RGBDFrame lr;
  lr.intrinsics = k_lr;
  lr.depth.create(k_lr.height, k_lr.width, CV_32F);
  for (int v = 0; v < k_lr.height; ++v)
    for (int u = 0; u < k_lr.width; ++u) {
      const Eigen::Vector3f ray = k_lr.backProject(u, v, 1.f);
      lr.depth.at<float>(v, u) = d / n.dot(ray);
    }
  lr.rgb = cv::Mat(lr.depth.size(), CV_8UC3, cv::Scalar(90, 90, 90));
  lr.mask = cv::Mat::zeros(lr.depth.size(), CV_8U);
  lr.mask(cv::Rect(20, 10, 30, 25)).setTo(255);
  // Each low-resolution sample's 3D point, projected with some high-resolution intrinsics, must land where
  // the high-resolution depth (bilinear between pixel centres) is that point's depth. A convention error
  // is a systematic shift, so the signed mean mismatch tells it from the methods' own smoothing errors.
  auto meanDepthMismatch = [&](const RGBDFrame& hr, const CameraIntrinsics& k_hr) {
    double sum = 0.0;
    int count = 0;
    // Away from the border, where the smoothers are one-sided.
    for (int v = 10; v < lr.height() - 10; ++v)
      for (int u = 10; u < lr.width() - 10; ++u) {
        const Eigen::Vector3f p = lr.intrinsics.backProject(u, v, lr.depth.at<float>(v, u));
        const Eigen::Vector2f uv = k_hr.project(p);
        cv::Mat z;
        cv::getRectSubPix(hr.depth, cv::Size(1, 1), cv::Point2f(uv.x(), uv.y()), z);
        sum += z.at<float>(0, 0) - p.z();
        ++count;
      }
    return std::abs(sum / count);
  };
  for (SuperResolutionMethod method : kAllMethods) {
    DepthSuperResolutionParams params;
    params.method = method;
    RGBDFrame hr;
    DepthSuperResolution(params).compute(lr, cv::Mat(), hr);
    ASSERT_EQ(hr.width(), hr.intrinsics.width);
    ASSERT_EQ(hr.height(), hr.intrinsics.height);
    EXPECT_LT(meanDepthMismatch(hr, hr.intrinsics), 0.35e-3)
        << toString(method) << ": a 3D point does not project to the same place at both resolutions";
    // Negative control: the corner convention (cx' = f cx) puts the same points half a pixel off.
    CameraIntrinsics corner = hr.intrinsics;
    corner.cx = lr.intrinsics.cx * 2;
    EXPECT_GT(meanDepthMismatch(hr, corner), 1.0e-3) << "the plane is too flat to tell the conventions apart";
    cv::Mat nearest_mask;
    cv::resize(lr.mask, nearest_mask, hr.mask.size(), 0, 0, cv::INTER_NEAREST);
    EXPECT_EQ(cv::countNonZero(hr.mask != nearest_mask), 0) << "mask not upsampled nearest";
    EXPECT_EQ(hr.steps.back(), "superres_x2_" + toString(method));
  }
}

// Holes stay holes (exactly the pixels whose nearest low-resolution pixel is a hole) and every output
// lies within the range of the valid low-resolution depths around it, for every method.
TEST(DepthSuperResolution, KeepsHolesAndStaysWithinNeighbourRange) {
  const int f = 2;
  const cv::Size hr(96, 64);
  cv::Mat truth(hr, CV_32F, cv::Scalar(0.8f));
  cv::circle(truth, cv::Point(40, 30), 15, cv::Scalar(1.3f), cv::FILLED);
  cv::Mat rgb(hr, CV_8UC3, cv::Scalar(30, 160, 30));
  cv::circle(rgb, cv::Point(40, 30), 15, cv::Scalar(200, 50, 50), cv::FILLED);
  cv::Mat depth_lr = degrade(truth, f, 0.004, 5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  depth_lr(cv::Rect(30, 5, 8, 6)).setTo(nan);  // a hole region
  depth_lr.at<float>(20, 10) = 0.f;            // a single invalid pixel, 0 as in 16-bit depth
  for (SuperResolutionMethod method : kAllMethods) {
    DepthSuperResolutionParams params;
    params.method = method;
    cv::Mat out;
    DepthSuperResolution(params).compute(rgb, depth_lr, depthEdges(rgb, depth_lr), out);
    for (int y = 0; y < hr.height; ++y)
      for (int x = 0; x < hr.width; ++x) {
        const int ly = y / f, lx = x / f;
        const float source = depth_lr.at<float>(ly, lx);
        const bool hole = !(source > 0.f);
        ASSERT_EQ(hole, std::isnan(out.at<float>(y, x))) << toString(method) << " at " << x << "," << y;
        if (hole) continue;
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int sy = ly + dy, sx = lx + dx;
            if (sy < 0 || sx < 0 || sy >= depth_lr.rows || sx >= depth_lr.cols) continue;
            const float z = depth_lr.at<float>(sy, sx);
            if (!(z > 0.f)) continue;
            lo = std::min(lo, z);
            hi = std::max(hi, z);
          }
        ASSERT_GE(out.at<float>(y, x), lo) << toString(method) << " at " << x << "," << y;
        ASSERT_LE(out.at<float>(y, x), hi) << toString(method) << " at " << x << "," << y;
      }
  }
}

TEST(DepthSuperResolution, FactorOnePassesFrameThrough) {
  RGBDFrame lr;
  lr.intrinsics = CameraIntrinsics::kinect1().scaled(0.1);
  lr.depth = cv::Mat(lr.intrinsics.height, lr.intrinsics.width, CV_32F, cv::Scalar(1.1f));
  lr.rgb = cv::Mat(lr.depth.size(), CV_8UC3, cv::Scalar(1, 2, 3));
  DepthSuperResolutionParams params;
  params.factor = 1;
  RGBDFrame out;
  DepthSuperResolution(params).compute(lr, cv::Mat(), out);
  EXPECT_EQ(out.depth.size(), lr.depth.size());
  EXPECT_EQ(cv::countNonZero(out.depth != lr.depth), 0);
  EXPECT_DOUBLE_EQ(out.intrinsics.cx, lr.intrinsics.cx);
  EXPECT_EQ(out.steps, lr.steps);
}

TEST(DepthSuperResolution, RejectsBadInput) {
  const cv::Mat depth(10, 12, CV_32F, cv::Scalar(1.f));
  const cv::Mat rgb(20, 24, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat out;
  DepthSuperResolutionParams params;
  params.factor = 3;
  EXPECT_THROW(DepthSuperResolution(params).compute(rgb, depth, cv::Mat(), out), InputError);
  params.factor = 4;  // colour is only 2x
  EXPECT_THROW(DepthSuperResolution(params).compute(rgb, depth, cv::Mat(), out), InputError);
  params.factor = 2;
  EXPECT_THROW(DepthSuperResolution(params).compute(rgb, cv::Mat(10, 12, CV_16U), cv::Mat(), out), InputError);
  EXPECT_THROW(DepthSuperResolution(params).compute(rgb, depth, cv::Mat(5, 5, CV_8U), out), InputError);
  EXPECT_THROW(superResolutionMethodFromString("lanczos"), InputError);
  EXPECT_EQ(superResolutionMethodFromString("jbu"), SuperResolutionMethod::kJointBilateral);
}

}  // namespace
}  // namespace kinect3d
