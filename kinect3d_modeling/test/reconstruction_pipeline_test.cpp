#include "kinect3d_modeling/reconstruction_pipeline.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/turntable_simulator.h"

namespace kinect3d {
namespace {

// A 640 x 480 frame with an object (mask 255, depth 0.7 m + a slope) in the rectangle x 300..339, y 100..129.
RGBDFrame objectFrame() {
  RGBDFrame f;
  f.intrinsics = CameraIntrinsics::kinect1();
  f.depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.5f));
  f.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 255, 0));
  for (int v = 100; v < 130; ++v) {
    for (int u = 300; u < 340; ++u) {
      f.depth.at<float>(v, u) = 0.7f + 0.001f * (u - 300);
      f.mask.at<uint8_t>(v, u) = 255;
      f.rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(u % 256, v % 256, 7);
    }
  }
  return f;
}

TEST(CropToObject, KeepsOnlyTheObjectBoxAndEveryPixelsRay) {
  const RGBDFrame f = objectFrame();
  const RGBDFrame c = cropToObject(f, 3);
  ASSERT_EQ(c.width(), 40 + 6);
  ASSERT_EQ(c.height(), 30 + 6);
  EXPECT_NO_THROW(c.validate("crop"));
  EXPECT_EQ(c.intrinsics.width, c.width());
  // The same pixel in both frames back-projects to the same 3D point, with the same colour.
  for (int v = 0; v < c.height(); ++v) {
    for (int u = 0; u < c.width(); ++u) {
      const int U = u + 297, V = v + 97;
      const float z = c.depth.at<float>(v, u);
      ASSERT_EQ(z, f.depth.at<float>(V, U));
      ASSERT_EQ(c.rgb.at<cv::Vec3b>(v, u), f.rgb.at<cv::Vec3b>(V, U));
      ASSERT_LT((c.intrinsics.backProject(u, v, z) - f.intrinsics.backProject(U, V, z)).norm(), 1e-6f);
    }
  }
  // A deep copy: the crop does not hold the full image.
  EXPECT_TRUE(c.depth.isContinuous());
  EXPECT_EQ(c.depth.total(), static_cast<size_t>(46 * 36));
}

TEST(CropToObject, AtTheImageBorderAndWithoutObject) {
  RGBDFrame f = objectFrame();
  const RGBDFrame border = cropToObject(f, 400);  // the margin is clipped to the image
  EXPECT_EQ(border.width(), 640);
  EXPECT_EQ(border.height(), 480);
  f.mask.setTo(0);
  const RGBDFrame empty = cropToObject(f, 3);
  EXPECT_EQ(empty.depth.total(), 0u);
}

TEST(KeptFrame, ParsesTheNamesAndRejectsOthers) {
  EXPECT_EQ(parseKeptFrame("none"), KeptFrame::kNone);
  EXPECT_EQ(parseKeptFrame("denoised"), KeptFrame::kDenoised);
  EXPECT_EQ(parseKeptFrame("registered"), KeptFrame::kRegistered);
  EXPECT_THROW(parseKeptFrame("raw"), InputError);
}

// Six views of the built-in box (the simulator's green screen: segmentation, denoising and registration all
// run), the fourth one broken (depth of another size): addViews must give the outcomes addView gives one by
// one, in scan order, the broken view failed and the others registered.
std::vector<RGBDFrame> boxScan() {
  TurntableSimulatorParams sim;
  sim.views = 24;
  const TurntableSimulator simulator(makeBuiltinObject("box"), sim);
  std::vector<RGBDFrame> frames;
  for (size_t i = 0; i < 6; ++i) {
    frames.push_back(simulator.renderView(i).frame);
    frames.back().view_id = static_cast<uint32_t>(i);
  }
  frames[3].depth = cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.8f));
  return frames;
}

// One preparing thread or two, a short or a longer queue: the outcomes (poses to the last bit) of addView one
// by one, in scan order.
TEST(ReconstructionPipeline, AddViewsOverlappedGivesTheOutcomesOfAddViewInOrder) {
  const std::vector<RGBDFrame> frames = boxScan();
  ReconstructionPipelineParameters params;
  params.kept_frame = KeptFrame::kDenoised;
  ReconstructionPipeline one_by_one(params);
  for (const RGBDFrame& f : frames) {
    ViewOutcome o;
    one_by_one.addView(f, o);
  }
  for (const auto& [ahead, preparers] : std::vector<std::pair<size_t, int>>{{2, 1}, {3, 2}, {1, 2}}) {
    ReconstructionPipeline overlapped(params);
    size_t next = 0;
    std::vector<uint32_t> done_order;
    overlapped.addViews(
        [&](RGBDFrame& f) {
          if (next >= frames.size()) return false;
          f = frames[next++];
          return true;
        },
        [&](const ViewOutcome& o) { done_order.push_back(o.view_id); }, ahead, preparers);
    const std::string with = "ahead " + std::to_string(ahead) + ", " + std::to_string(preparers) + " preparers";
    ASSERT_EQ(overlapped.outcomes().size(), frames.size()) << with;
    EXPECT_EQ(done_order, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5})) << with;
    for (size_t i = 0; i < frames.size(); ++i) {
      const ViewOutcome& a = one_by_one.outcomes()[i];
      const ViewOutcome& b = overlapped.outcomes()[i];
      EXPECT_EQ(b.view_id, i) << with;
      EXPECT_EQ(a.registered, b.registered) << "view " << i << ", " << with;
      EXPECT_EQ(a.status, b.status) << "view " << i << ", " << with;
      EXPECT_EQ(a.pose, b.pose) << "view " << i << ", " << with;
      EXPECT_EQ(static_cast<bool>(a.frame), static_cast<bool>(b.frame)) << "view " << i << ", " << with;
    }
    EXPECT_FALSE(overlapped.outcomes()[3].registered) << with;
    for (size_t i : {0, 1, 2, 4, 5}) EXPECT_TRUE(overlapped.outcomes()[i].registered) << "view " << i << ", " << with;
  }
}

TEST(ReconstructionPipeline, AddViewsStopsAndRethrowsWhenTheReaderThrows) {
  const std::vector<RGBDFrame> frames = boxScan();
  for (int preparers : {1, 2}) {
    ReconstructionPipeline pipeline(ReconstructionPipelineParameters{});
    size_t next = 0, done = 0;
    EXPECT_THROW(pipeline.addViews(
                     [&](RGBDFrame& f) {
                       if (next == 2) throw std::runtime_error("disk gone");
                       f = frames[next++];
                       return true;
                     },
                     [&](const ViewOutcome&) { ++done; }, 3, preparers),
                 std::runtime_error);
    EXPECT_EQ(done, 2u) << preparers;  // the views read before the failure were still registered
    EXPECT_EQ(pipeline.outcomes().size(), 2u) << preparers;
    EXPECT_EQ(next, 2u) << "the reader was called again after it threw";
  }
}

TEST(ReconstructionPipeline, AddViewsStopsTheReadersAndRethrowsWhenDoneThrows) {
  const std::vector<RGBDFrame> frames = boxScan();
  ReconstructionPipeline pipeline(ReconstructionPipelineParameters{});
  size_t next = 0, done = 0;
  EXPECT_THROW(pipeline.addViews(
                   [&](RGBDFrame& f) {
                     if (next >= frames.size()) return false;
                     f = frames[next++];
                     return true;
                   },
                   [&](const ViewOutcome&) {
                     if (++done == 2) throw std::runtime_error("report full");
                   },
                   3, 2),
               std::runtime_error);
  EXPECT_EQ(done, 2u);
  EXPECT_LE(next, 2u + 3u);  // at most `ahead` views read beyond the ones registered
}

}  // namespace
}  // namespace kinect3d
