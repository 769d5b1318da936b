#pragma once
// Watches the camera topics view_selector synchronises and names every frame that cannot become a
// view, so that nothing is lost without a word between the camera (or a bag) and the view selection:
//  - a gap on one topic: frames dropped by the driver, the recording or the network. A gap is an
//    interval between consecutive stamps longer than gap_factor times the stream's period, the median
//    of its last intervals (a median, so the gap itself does not raise the period);
//  - a message that found no partner on the other topics: message_filters' ApproximateTime drops
//    such a message silently once a later set is matched. Each one is reported with the topics that
//    had no message within max_interval of its stamp (a frame whose depth, or camera_info, is missing);
//  - a stamp that goes backwards (a bag played in a loop, a clock reset).
// ROS-free bookkeeping on stamps (seconds); the node logs the events.
#include <cstddef>
#include <deque>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace kinect3d {

class FrameStreamMonitor {
 public:
  struct Params {
    double gap_factor = 1.8;     ///< an interval longer than this many periods is a gap
    size_t period_window = 9;    ///< intervals the period is the median of (at least 2 needed)
    double max_interval = 0.02;  ///< s; a partner within this of a stamp counts as present (the synchroniser's)
    size_t history = 256;        ///< stamps kept per topic
  };

  struct Event {
    enum Kind { kGap, kUnmatched, kBackwards } kind;
    std::string topic;  ///< the topic the event is about
    double stamp = 0;   ///< the stamp it names (for a gap, the first stamp after it)
    size_t frames = 0;  ///< frames missing in a gap (estimated from the period)
    std::string text;   ///< a sentence naming the topic, the stamp and what was wrong
  };

  FrameStreamMonitor(std::vector<std::string> topics, const Params& params);
  explicit FrameStreamMonitor(std::vector<std::string> topics) : FrameStreamMonitor(std::move(topics), Params()) {}

  /// A message arrived on topic `index` (0-based, in the order given) with this stamp; returns a gap or
  /// backwards-stamp event, if any. Call it before the synchroniser sees the message.
  std::vector<Event> received(size_t index, double stamp);
  /// The synchroniser emitted a set with these stamps (one per topic): returns every earlier message
  /// of any topic that was never part of a set.
  std::vector<Event> matched(const std::vector<double>& stamps);
  /// The stream ended: every message not part of a set so far.
  std::vector<Event> flush();

  size_t missingFrames() const { return missing_frames_; }  ///< sum of the gaps' frames, all topics
  size_t unmatchedMessages() const { return unmatched_; }
  size_t gaps() const { return gaps_; }

 private:
  struct Entry {
    double stamp;
    bool matched;
  };
  struct Stream {
    std::string topic;
    std::deque<Entry> pending;  ///< received, not yet matched or reported
    std::deque<double> recent;  ///< the last `history` stamps (pending or not), for partner checks
    std::deque<double> intervals;
    bool has_last = false;
    double last = 0;
  };
  Event unmatchedEvent(size_t index, double stamp) const;

  Params params_;
  std::vector<Stream> streams_;
  size_t missing_frames_ = 0, unmatched_ = 0, gaps_ = 0;
};

/// Keeps warnings about a faulty stream readable: at most `burst` messages per key within `window`
/// seconds; the ones held back are counted and named in the next message let through.
class WarningLimiter {
 public:
  explicit WarningLimiter(size_t burst = 5, double window = 10.0) : burst_(burst), window_(window) {}
  /// True when a warning with this key may be logged at time `now` (s). `*held_back` is then the number
  /// of warnings with this key that were not logged since the last one that was.
  bool allow(const std::string& key, double now, size_t* held_back);

 private:
  struct State {
    std::deque<double> times;
    size_t held_back = 0;
  };
  size_t burst_;
  double window_;
  std::map<std::string, State> states_;
};

}  // namespace kinect3d
