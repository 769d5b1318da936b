#include "kinect3d_registration/loop_closure_detector.h"

#include <gtest/gtest.h>
#include <pcl/common/transforms.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/turntable_simulator.h"

using namespace kinect3d;

namespace {

/// Clouds of a simulated 15-view (24 degree) Kinect v1 turntable scan of `object`, moved into the
/// object frame by the ground-truth poses (what pairwise registration gives, without its drift).
std::vector<ViewCloud::ConstPtr> turntableClouds(const std::string& object, int views) {
  TurntableSimulatorParams sim;
  sim.views = views;
  const TurntableSimulator simulator(makeBuiltinObject(object), sim);
  const PartialCloudBuilder builder;
  std::vector<ViewCloud::ConstPtr> clouds;
  for (int i = 0; i < views; ++i) {
    SimulatedView view = simulator.renderView(i);
    view.frame.mask = view.gt_mask;
    ViewCloud cloud;
    builder.compute(view.frame, cloud);
    ViewCloud::Ptr moved(new ViewCloud);
    pcl::transformPointCloudWithNormals(cloud, *moved, Eigen::Matrix4f(view.pose.matrix().cast<float>()));
    clouds.push_back(moved);
  }
  return clouds;
}

}  // namespace

TEST(LoopClosureDetector, OverlapIsOneWithItselfAndZeroWhenMovedAway) {
  const auto clouds = turntableClouds("box", 15);
  const LoopClosureDetector detector;
  EXPECT_DOUBLE_EQ(detector.overlapFraction(*clouds[0], *clouds[0]), 1.0);
  ViewCloud moved;
  pcl::transformPointCloudWithNormals(*clouds[0], moved, Eigen::Affine3f(Eigen::Translation3f(0.3f, 0.f, 0.f)));
  EXPECT_LT(detector.overlapFraction(*clouds[0], moved), 0.05);
  EXPECT_EQ(detector.overlapFraction(*clouds[0], ViewCloud()), 0.0);
}

TEST(LoopClosureDetector, FullTurnClosesBetweenTheFirstAndLastViews) {
  const auto clouds = turntableClouds("box", 15);
  LoopClosureCandidate loop;
  Eigen::MatrixXd f;
  LoopClosureDetector().detect(clouds, loop, &f);
  ASSERT_TRUE(loop.found);
  // View 14 is 24 degrees from view 0, as close as neighbours: the overlap rises again at the end of the turn.
  EXPECT_EQ(loop.start, 0);
  EXPECT_EQ(loop.end, 14);
  EXPECT_GT(f(0, 14), f(0, 13));
  EXPECT_GT(f(0, 14), f(0, 7));
  EXPECT_DOUBLE_EQ(loop.overlap, f(0, 14));
}

TEST(LoopClosureDetector, HalfTurnHasNoLoopClosure) {
  auto clouds = turntableClouds("box", 15);
  clouds.resize(8);  // 0 .. 168 degrees: no view comes back to an earlier one
  LoopClosureCandidate loop;
  LoopClosureDetector().detect(clouds, loop);
  EXPECT_FALSE(loop.found) << "loop " << loop.start << " <-> " << loop.end << " overlap " << loop.overlap;
}

TEST(LoopClosureDetector, MissingViewsOverlapNothingAndDoNotBreakDetection) {
  auto clouds = turntableClouds("box", 15);
  clouds[3] = nullptr;
  clouds[14].reset(new ViewCloud);
  LoopClosureCandidate loop;
  LoopClosureDetector().detect(clouds, loop);
  ASSERT_TRUE(loop.found);
  EXPECT_LE(loop.start, 1);
  EXPECT_EQ(loop.end, 13);  // 48 degrees from view 0, the last view that is there
}
