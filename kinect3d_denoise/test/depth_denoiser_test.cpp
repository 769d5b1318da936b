#include "kinect3d_denoise/depth_denoiser.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include "nan_mask.h"

#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_test/shared_data.h"

namespace kinect3d {
namespace {

const float kNaN = std::nanf("");

TEST(DepthDenoiser, MethodNamesRoundTrip) {
  for (DenoiseMethod m : allDenoiseMethods()) EXPECT_EQ(denoiseMethodFromString(toString(m)), m);
  EXPECT_THROW(denoiseMethodFromString("bilateral"), InputError);
}

TEST(DepthDenoiser, EveryMethodFillsAndNoneDoesNot) {
  cv::Mat depth(40, 40, CV_32FC1, cv::Scalar(1.f));
  cv::Mat rgb(40, 40, CV_8UC3, cv::Scalar(128, 128, 128));
  depth(cv::Rect(10, 10, 8, 8)).setTo(kNaN);
  for (DenoiseMethod m : allDenoiseMethods()) {
    DepthDenoiserParams p;
    p.method = m;
    cv::Mat out;
    DepthDenoiser(p).compute(rgb, depth, cv::Mat(), out);
    const int holes = kinect3d_test::nanCount(out);
    if (m == DenoiseMethod::kNone)
      EXPECT_EQ(holes, 64) << toString(m);
    else
      EXPECT_EQ(holes, 0) << toString(m);
  }
}

// A scene with a foreground square in front of a slanted background, a shadow hole left of it,
// random holes, two colours and some texture; `shift` moves the square so frames differ.
void shadowScene(int size, int shift, cv::Mat* rgb, cv::Mat* depth) {
  *rgb = cv::Mat(size, size, CV_8UC3);
  *depth = cv::Mat(size, size, CV_32FC1);
  cv::RNG rng(3 + shift);
  const cv::Rect square(size / 3 + shift, size / 4, size / 3, size / 2);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      const bool fg = square.contains(cv::Point(u, v));
      depth->at<float>(v, u) = fg ? 1.0f : 2.0f + 0.002f * u;
      const int c = (fg ? 180 : 60) + rng.uniform(0, 12);
      rgb->at<cv::Vec3b>(v, u) = cv::Vec3b(c, c / 2, 255 - c);
      if (rng.uniform(0.f, 1.f) < 0.03f) depth->at<float>(v, u) = kNaN;
    }
  (*depth)(cv::Rect(square.x - 5, square.y, 5, square.height)).setTo(kNaN);  // the shadow
}

TEST(DepthDenoiser, OneDenoiserOverAStreamGivesWhatFreshOnesGive) {
  // Buffers are kept from frame to frame (and across a size change): each result must be what a
  // new denoiser computes, and earlier results must not be overwritten by later frames.
  DepthDenoiser stream;
  std::vector<cv::Mat> kept;
  const std::vector<std::pair<int, int>> frames = {{64, 0}, {64, 5}, {48, 2}, {64, 0}};
  for (const auto& [size, shift] : frames) {
    cv::Mat rgb, depth, out, edges, fresh_out, fresh_edges;
    shadowScene(size, shift, &rgb, &depth);
    stream.compute(rgb, depth, cv::Mat(), out, &edges);
    DepthDenoiser().compute(rgb, depth, cv::Mat(), fresh_out, &fresh_edges);
    ASSERT_EQ(kinect3d_test::nanCount(out), kinect3d_test::nanCount(fresh_out));
    EXPECT_EQ(cv::countNonZero((out != fresh_out) & (fresh_out == fresh_out)), 0) << size << " " << shift;
    EXPECT_EQ(cv::countNonZero(edges != fresh_edges), 0);
    kept.push_back(out);
  }
  cv::Mat rgb, depth, again;
  shadowScene(64, 0, &rgb, &depth);
  DepthDenoiser().compute(rgb, depth, cv::Mat(), again);
  EXPECT_EQ(cv::countNonZero((kept.front() != again) & (again == again)), 0);  // frame 1 untouched
  // A copy of a denoiser has buffers of its own: both give the same answer.
  DepthDenoiser copy = stream;
  cv::Mat a, b;
  copy.compute(rgb, depth, cv::Mat(), a);
  stream.compute(rgb, depth, cv::Mat(), b);
  EXPECT_EQ(cv::countNonZero((a != b) & (a == a)), 0);
}

TEST(DepthDenoiser, FaintColourEdgeKeepsTheForegroundOutOfItsShadow) {
  // A foreground square (depth 1) on a background (depth 2 + a slight slant) of almost its colour
  // (6 grey levels apart, under the global Canny thresholds because of a black/white edge elsewhere),
  // with a 6 px shadow hole on the background left of the square, as a Kinect casts it. The shadow
  // region's low colour variance lowers the thresholds there (4.2.1), the faint edge bounds it (E2),
  // and the hole must be filled from the background: no foreground depth leaks into it.
  const int size = 80;
  cv::Mat rgb(size, size, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat depth(size, size, CV_32FC1);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) depth.at<float>(v, u) = 2.0f + 0.001f * u;
  const cv::Rect square(30, 20, 30, 40);
  depth(square).setTo(1.0f);
  rgb(square).setTo(cv::Scalar(106, 106, 106));
  rgb.colRange(0, 6).setTo(cv::Scalar(0, 0, 0));  // the strong edge
  rgb.colRange(6, 10).setTo(cv::Scalar(255, 255, 255));
  const cv::Rect shadow(square.x - 6, square.y, 6, square.height);
  depth(shadow).setTo(kNaN);
  cv::Mat out, edges;
  DepthDenoiser().compute(rgb, depth, cv::Mat(), out, &edges);
  ASSERT_EQ(kinect3d_test::nanCount(out(shadow)), 0);
  int leaked = 0;
  for (int v = shadow.y; v < shadow.y + shadow.height; ++v)
    for (int u = shadow.x; u < shadow.x + shadow.width; ++u) leaked += out.at<float>(v, u) < 1.9f;
  EXPECT_EQ(leaked, 0);
  // ... and the square keeps its own depth right up to its rim.
  for (int v = square.y + 1; v < square.y + square.height - 1; ++v)
    EXPECT_NEAR(out.at<float>(v, square.x), 1.0f, 1e-4f) << v;
}

TEST(DepthDenoiser, HolesAreFilledFromTheMeasuredDepthAndValidPixelsAreDenoised) {
  // Eq. 4.8 sums D_in: the hole is filled from the measured depth, not from its denoised copy. On a
  // slanted plane the denoised pixels next to the hole are one-sided means (shifted by a fraction
  // of the slope away from the hole), so a fill from them differs from the fill from the input.
  const int size = 48;
  cv::RNG rng(7);
  cv::Mat depth(size, size, CV_32FC1);
  cv::Mat rgb(size, size, CV_8UC3, cv::Scalar(90, 120, 150));
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) depth.at<float>(v, u) = 1.0f + 0.01f * u + 0.004f * v + rng.uniform(-2e-3f, 2e-3f);
  const cv::Rect hole(18, 16, 9, 12);
  depth(hole).setTo(kNaN);
  const DepthDenoiserParams params;
  cv::Mat out, edges;
  DepthDenoiser(params).compute(rgb, depth, cv::Mat(), out, &edges);
  cv::Mat filled, denoised;
  TrilateralHoleFiller(params.fill).compute(rgb, depth, edges, filled);
  HomogeneousRegionDenoiserParams denoise = params.denoise;
  denoise.kernel = params.fill.kernel;
  HomogeneousRegionDenoiser(denoise).compute(rgb, depth, edges, denoised);
  ASSERT_EQ(kinect3d_test::nanCount(out), 0);
  double denoised_moved = 0;
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      if (hole.contains(cv::Point(u, v))) {
        EXPECT_FLOAT_EQ(out.at<float>(v, u), filled.at<float>(v, u)) << u << " " << v;
      } else {
        EXPECT_FLOAT_EQ(out.at<float>(v, u), denoised.at<float>(v, u)) << u << " " << v;
        denoised_moved = std::max(denoised_moved, double(std::abs(denoised.at<float>(v, u) - depth.at<float>(v, u))));
      }
    }
  EXPECT_GT(denoised_moved, 1e-3);  // the valid pixels were denoised (and would have moved the fill)
}

TEST(DepthDenoiser, WithAMaskFillsInsideItsDilationAndReturnsDepthMasked) {
  cv::Mat depth(60, 60, CV_32FC1, cv::Scalar(1.f));
  cv::Mat rgb(60, 60, CV_8UC3, cv::Scalar(100, 100, 100));
  cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  mask(cv::Rect(10, 10, 30, 30)).setTo(255);
  depth(cv::Rect(20, 20, 6, 6)).setTo(kNaN);  // inside the object
  depth(cv::Rect(38, 20, 6, 6)).setTo(kNaN);  // on its rim
  depth(cv::Rect(50, 50, 6, 6)).setTo(kNaN);  // far outside
  DepthDenoiserParams p;
  cv::Mat out;
  RGBDFrame in, result;
  in.rgb = rgb;
  in.depth = depth;
  in.mask = mask;
  in.intrinsics = CameraIntrinsics::kinect1().scaled(60.0 / 640.0);
  in.intrinsics.width = in.intrinsics.height = 60;
  DepthDenoiser(p).compute(in, result);
  out = result.depth;
  EXPECT_EQ(kinect3d_test::nanCount(out(cv::Rect(10, 10, 30, 30))), 0);
  EXPECT_EQ(cv::countNonZero((out == out) & (mask == 0)), 0);  // masked
  ASSERT_FALSE(result.steps.empty());
  EXPECT_EQ(result.steps.back(), "denoise:trilateral");
}

// ---- real Kinect frames ------------------------------------------------------------------------

struct RealFrame {
  std::string name;
  cv::Mat rgb, depth;
};

std::vector<RealFrame> realFrames() {
  std::vector<RealFrame> frames;
  namespace fs = std::filesystem;
  const fs::path grabber = kinect3d_test::sharedData("kinect_frames/pcl_grabber");
  if (fs::is_directory(grabber)) {
    for (const auto& e : fs::directory_iterator(grabber)) {
      const std::string p = e.path().string();
      const std::string suffix = "_depth.tiff";
      if (p.size() < suffix.size() || p.compare(p.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      const std::string prefix = p.substr(0, p.size() - suffix.size());
      frames.push_back({e.path().filename().string(), readColorImage(prefix + "_rgb.tiff"),
                        depthFromUint16(readSingleChannelImage(p), 1000.0)});
    }
  }
  const fs::path tum = kinect3d_test::sharedData("tum_frames");
  for (const std::string& stem : {"TUM", "fr1_desk_a", "fr1_desk_b"}) {
    const fs::path color = tum / (stem + "_color.png"), depth = tum / (stem + "_depth.png");
    if (fs::exists(color) && fs::exists(depth))
      frames.push_back(
          {stem, readColorImage(color.string()), depthFromUint16(readSingleChannelImage(depth.string()), 5000.0)});
  }
  return frames;
}

// Checks the two properties the issue asks of real frames: every filled pixel lies within the range
// of the valid pixels around its hole, and filled depth does not cross clean depth edges (each
// filled pixel off the edges lies within the range of the valid pixels it can reach without
// crossing an edge, i.e. of its 4-connected edge-free component near the holes).
void checkFill(const RealFrame& f) {
  SCOPED_TRACE(f.name);
  ASSERT_EQ(f.rgb.size(), f.depth.size());
  DepthDenoiserParams params;
  cv::Mat out, edges;
  DepthDenoiser(params).compute(f.rgb, f.depth, cv::Mat(), out, &edges);
  const cv::Mat all_holes = kinect3d_test::nanMask(f.depth);
  // Holes are filled between readings; the border band outside every reading stays a hole.
  const cv::Rect readings = cv::boundingRect(f.depth > 0.f);
  cv::Mat holes = cv::Mat::zeros(all_holes.size(), CV_8UC1);
  all_holes(readings).copyTo(holes(readings));
  const cv::Mat filled = holes & (out == out);
  EXPECT_GT(cv::countNonZero(holes), 1000);
  EXPECT_GT(cv::countNonZero(filled), 0.95 * cv::countNonZero(holes));
  EXPECT_EQ(cv::countNonZero((all_holes & ~holes) & (out == out)), 0) << "filled outside the readings' box";
  const int reach = params.fill.max_window / 2 + params.denoise.window / 2 + 2;
  cv::Mat near;
  cv::dilate(holes, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)));
  cv::Mat valid = ~holes;
  // (1) range of the valid pixels around each hole.
  cv::Mat hole_labels;
  const int n_holes = cv::connectedComponents(holes, hole_labels, 8, CV_32S);
  std::vector<float> lo(n_holes, std::numeric_limits<float>::infinity()), hi(n_holes, -lo[0]);
  {
    cv::Mat spread;  // each valid pixel near a hole, credited to every hole within reach
    for (int l = 1; l < n_holes; ++l) {
      cv::Rect box = cv::boundingRect(hole_labels == l);
      box = cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach, box.height + 2 * reach) &
            cv::Rect(0, 0, f.depth.cols, f.depth.rows);
      cv::Mat region;
      cv::dilate(hole_labels(box) == l, region,
                 cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reach + 1, 2 * reach + 1)));
      for (int v = 0; v < box.height; ++v)
        for (int u = 0; u < box.width; ++u) {
          if (!region.at<uint8_t>(v, u)) continue;
          const float z = f.depth.at<float>(box.y + v, box.x + u);
          if (std::isnan(z)) continue;
          lo[l] = std::min(lo[l], z);
          hi[l] = std::max(hi[l], z);
        }
    }
  }
  int outside_range = 0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      if (!filled.at<uint8_t>(v, u)) continue;
      const int l = hole_labels.at<int>(v, u);
      const float z = out.at<float>(v, u);
      outside_range += (z < lo[l] - 1e-5f || z > hi[l] + 1e-5f);
    }
  EXPECT_EQ(outside_range, 0);
  // (2) no crossing of clean edges.
  cv::Mat free = near & (edges == 0), labels;
  const int n = cv::connectedComponents(free, labels, 4, CV_32S);
  std::vector<float> clo(n, std::numeric_limits<float>::infinity()), chi(n, -clo[0]);
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const int l = labels.at<int>(v, u);
      const float z = f.depth.at<float>(v, u);
      if (l == 0 || std::isnan(z)) continue;
      clo[l] = std::min(clo[l], z);
      chi[l] = std::max(chi[l], z);
    }
  int crossing = 0, checked = 0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const int l = labels.at<int>(v, u);
      if (!filled.at<uint8_t>(v, u) || l == 0 || !std::isfinite(clo[l])) continue;
      const float z = out.at<float>(v, u);
      ++checked;
      crossing += (z < clo[l] - 1e-5f || z > chi[l] + 1e-5f);
    }
  EXPECT_GT(checked, 0);
  EXPECT_EQ(crossing, 0) << "of " << checked << " filled pixels";
}

TEST(DepthDenoiser, BorderBandWithoutReadingsStaysAHoleUnlessAskedFor) {
  // A plane with a 30-column band without readings on the left (as registration to the colour camera
  // leaves it) and a hole inside: the inner hole is filled, the band is not, and the inside is what the
  // method gives on the cropped image.
  cv::Mat rgb(60, 80, CV_8UC3, cv::Scalar(120, 100, 80)), depth(60, 80, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) depth.at<float>(v, u) = 0.8f + 0.001f * u;
  depth.colRange(0, 30).setTo(std::numeric_limits<float>::quiet_NaN());
  depth(cv::Rect(50, 25, 6, 6)).setTo(std::numeric_limits<float>::quiet_NaN());
  for (DenoiseMethod method : {DenoiseMethod::kTrilateral, DenoiseMethod::kMedian}) {
    DepthDenoiserParams p;
    p.method = method;
    cv::Mat out, edges, cropped;
    DepthDenoiser(p).compute(rgb, depth, cv::Mat(), out, &edges);
    EXPECT_EQ(cv::countNonZero(out.colRange(0, 30) == out.colRange(0, 30)), 0) << toString(method);
    EXPECT_NEAR(out.at<float>(28, 53), 0.8f + 0.001f * 53, 0.002) << toString(method);
    EXPECT_EQ(edges.size(), depth.size());
    DepthDenoiser(p).compute(rgb.colRange(30, 80).clone(), depth.colRange(30, 80).clone(), cv::Mat(), cropped);
    EXPECT_EQ(cv::norm(out.colRange(30, 80), cropped, cv::NORM_INF), 0.0) << toString(method);
    p.fill_beyond_readings = true;
    DepthDenoiser(p).compute(rgb, depth, cv::Mat(), out);
    EXPECT_GT(cv::countNonZero(out.colRange(0, 30) == out.colRange(0, 30)), 30 * 60 / 2) << toString(method);
  }
}

TEST(DepthDenoiser, RealKinectFramesAreFilledWithinRangeAndWithoutCrossingEdges) {
  KINECT3D_REQUIRE_SHARED_DATA("kinect_frames/pcl_grabber");
  KINECT3D_REQUIRE_SHARED_DATA("tum_frames");
  const std::vector<RealFrame> frames = realFrames();
  ASSERT_GE(frames.size(), 4u);
  for (const RealFrame& f : frames) checkFill(f);
}

}  // namespace
}  // namespace kinect3d
