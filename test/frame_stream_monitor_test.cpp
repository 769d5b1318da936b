// FrameStreamMonitor: gaps on one topic, messages without partners, restarts; WarningLimiter.
#include "ros/frame_stream_monitor.h"

#include <gtest/gtest.h>

namespace {

using kinect3d::FrameStreamMonitor;

const std::vector<std::string> kTopics = {"camera/rgb/image_raw", "camera/depth_registered/image_raw",
                                          "camera/rgb/camera_info"};

/// Feeds one frame (the given topics at this stamp) and, when all three came, the synchroniser's set.
std::vector<FrameStreamMonitor::Event> feed(FrameStreamMonitor* m, double stamp,
                                            std::vector<bool> present = {1, 1, 1}) {
  std::vector<FrameStreamMonitor::Event> events;
  for (size_t i = 0; i < 3; ++i) {
    if (!present[i]) continue;
    for (auto& e : m->received(i, stamp)) events.push_back(e);
  }
  if (present[0] && present[1] && present[2]) {
    for (auto& e : m->matched({stamp, stamp, stamp})) events.push_back(e);
  }
  return events;
}

TEST(FrameStreamMonitor, AnUnbrokenStreamGivesNoEvent) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 40; ++i) EXPECT_TRUE(feed(&m, 100.0 + i / 30.0).empty()) << "frame " << i;
  EXPECT_TRUE(m.flush().empty());
  EXPECT_EQ(m.missingFrames(), 0u);
  EXPECT_EQ(m.unmatchedMessages(), 0u);
}

TEST(FrameStreamMonitor, AGapOnEveryTopicNamesEachTopicTheStampsAndTheFramesMissing) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(feed(&m, 10.0 + i).empty());
  const auto events = feed(&m, 17.0);  // frames at 15 and 16 dropped everywhere
  ASSERT_EQ(events.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(events[i].kind, FrameStreamMonitor::Event::kGap);
    EXPECT_EQ(events[i].topic, kTopics[i]);
    EXPECT_EQ(events[i].frames, 2u);
    EXPECT_DOUBLE_EQ(events[i].stamp, 17.0);
    EXPECT_NE(events[i].text.find(kTopics[i]), std::string::npos) << events[i].text;
    EXPECT_NE(events[i].text.find("14.000 and 17.000"), std::string::npos) << events[i].text;
  }
  // The gap did not become the period: the next one-second step is no gap, the next 2 s step is.
  EXPECT_TRUE(feed(&m, 18.0).empty());
  EXPECT_EQ(feed(&m, 20.0).size(), 3u);
  EXPECT_EQ(m.missingFrames(), 3u * 2 + 3u * 1);
}

TEST(FrameStreamMonitor, JitterBelowTheGapFactorIsNoGap) {
  FrameStreamMonitor m(kTopics);
  const double stamps[] = {0.0, 0.033, 0.070, 0.100, 0.140, 0.166, 0.215, 0.233};
  for (double t : stamps) EXPECT_TRUE(feed(&m, t).empty()) << t;
}

TEST(FrameStreamMonitor, AFrameWithoutDepthIsNamedWithTheMissingTopicWhenTheNextSetIsMatched) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(feed(&m, i).empty());
  // Frame 3 lacks its depth: the depth stream has a gap, rgb and camera_info at 3 wait unmatched.
  EXPECT_TRUE(feed(&m, 3.0, {1, 0, 1}).empty());
  const auto events = feed(&m, 4.0);
  std::vector<FrameStreamMonitor::Event> unmatched, gaps;
  for (const auto& e : events) (e.kind == FrameStreamMonitor::Event::kGap ? gaps : unmatched).push_back(e);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].topic, kTopics[1]);
  ASSERT_EQ(unmatched.size(), 2u);
  EXPECT_EQ(unmatched[0].topic, kTopics[0]);
  EXPECT_EQ(unmatched[1].topic, kTopics[2]);
  for (const auto& e : unmatched) {
    EXPECT_DOUBLE_EQ(e.stamp, 3.0);
    EXPECT_NE(e.text.find("stamp 3.000"), std::string::npos) << e.text;
    EXPECT_NE(e.text.find("no message on " + kTopics[1]), std::string::npos) << e.text;
  }
  EXPECT_EQ(m.unmatchedMessages(), 2u);
}

TEST(FrameStreamMonitor, AMissingCameraInfoIsNamed) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(feed(&m, i).empty());
  EXPECT_TRUE(feed(&m, 3.0, {1, 1, 0}).empty());
  bool named = false;
  for (const auto& e : feed(&m, 4.0)) {
    if (e.kind == FrameStreamMonitor::Event::kUnmatched && e.topic == kTopics[0]) {
      named = e.text.find("no message on camera/rgb/camera_info") != std::string::npos;
    }
  }
  EXPECT_TRUE(named);
}

TEST(FrameStreamMonitor, FlushNamesWhatNeverFoundAPartner) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(feed(&m, i).empty());
  ASSERT_TRUE(feed(&m, 3.0, {1, 0, 0}).empty());
  const auto events = m.flush();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].topic, kTopics[0]);
  EXPECT_NE(events[0].text.find("no message on " + kTopics[1] + " or " + kTopics[2]), std::string::npos)
      << events[0].text;
  EXPECT_TRUE(m.flush().empty()) << "reported twice";
}

TEST(FrameStreamMonitor, AStampGoingBackwardsIsARestartNotAGap) {
  FrameStreamMonitor m(kTopics);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(feed(&m, 50.0 + i).empty());
  const auto events = feed(&m, 50.0);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, FrameStreamMonitor::Event::kBackwards);
  EXPECT_TRUE(feed(&m, 51.0).empty());
}

TEST(WarningLimiter, LetsABurstThroughThenCountsWhatItHeldBack) {
  kinect3d::WarningLimiter limiter(2, 10.0);
  size_t held = 99;
  EXPECT_TRUE(limiter.allow("a", 0.0, &held));
  EXPECT_EQ(held, 0u);
  EXPECT_TRUE(limiter.allow("a", 1.0, &held));
  EXPECT_FALSE(limiter.allow("a", 2.0, &held));
  EXPECT_FALSE(limiter.allow("a", 3.0, &held));
  EXPECT_TRUE(limiter.allow("b", 3.0, &held)) << "keys are independent";
  EXPECT_TRUE(limiter.allow("a", 10.5, &held));
  EXPECT_EQ(held, 2u);
}

}  // namespace
