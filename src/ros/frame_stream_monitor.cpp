#include "ros/frame_stream_monitor.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kinect3d {
namespace {

std::string fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

}  // namespace

FrameStreamMonitor::FrameStreamMonitor(std::vector<std::string> topics, const Params& params) : params_(params) {
  for (auto& topic : topics) {
    Stream s;
    s.topic = std::move(topic);
    streams_.push_back(std::move(s));
  }
}

std::vector<FrameStreamMonitor::Event> FrameStreamMonitor::received(size_t index, double stamp) {
  std::vector<Event> events;
  Stream& s = streams_.at(index);
  if (s.has_last) {
    const double dt = stamp - s.last;
    if (dt < 0) {
      Event e{Event::kBackwards, s.topic, stamp, 0, ""};
      e.text = s.topic + ": stamp " + fixed(stamp, 3) + " is " + fixed(-dt, 3) + " s before the previous one (" +
               fixed(s.last, 3) + "); the stream restarted (a bag played again, a clock reset?)";
      events.push_back(e);
      s.intervals.clear();
    } else if (s.intervals.size() >= 2) {
      std::vector<double> sorted(s.intervals.begin(), s.intervals.end());
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double period = sorted[sorted.size() / 2];
      if (period > 0 && dt > params_.gap_factor * period) {
        const size_t missing = static_cast<size_t>(std::max(1.0, std::round(dt / period) - 1.0));
        Event e{Event::kGap, s.topic, stamp, missing, ""};
        e.text = s.topic + ": " + std::to_string(missing) + " frame" + (missing == 1 ? "" : "s") +
                 " missing between stamps " + fixed(s.last, 3) + " and " + fixed(stamp, 3) + " (a gap of " +
                 fixed(dt, 3) + " s in a stream of one frame every " + fixed(period, 3) + " s): dropped by the " +
                 "camera, the recording or the network";
        events.push_back(e);
        ++gaps_;
        missing_frames_ += missing;
      }
    }
    // A gap is not a period: only intervals that are not gaps feed the median.
    if (dt >= 0 && events.empty()) {
      s.intervals.push_back(dt);
      if (s.intervals.size() > params_.period_window) s.intervals.pop_front();
    }
  }
  s.has_last = true;
  s.last = stamp;
  s.pending.push_back({stamp, false});
  s.recent.push_back(stamp);
  if (s.recent.size() > params_.history) s.recent.pop_front();
  // A message never matched is reported by matched() or flush(); bound the bookkeeping all the same.
  while (s.pending.size() > params_.history) {
    if (!s.pending.front().matched) events.push_back(unmatchedEvent(index, s.pending.front().stamp)), ++unmatched_;
    s.pending.pop_front();
  }
  return events;
}

FrameStreamMonitor::Event FrameStreamMonitor::unmatchedEvent(size_t index, double stamp) const {
  std::vector<std::string> absent;
  for (size_t j = 0; j < streams_.size(); ++j) {
    if (j == index) continue;
    const auto& recent = streams_[j].recent;
    const bool present = std::any_of(recent.begin(), recent.end(),
                                     [&](double t) { return std::fabs(t - stamp) <= params_.max_interval; });
    if (!present) absent.push_back(streams_[j].topic);
  }
  Event e{Event::kUnmatched, streams_[index].topic, stamp, 0, ""};
  e.text = streams_[index].topic + " frame at stamp " + fixed(stamp, 3) + " skipped: ";
  if (absent.empty()) {
    e.text += "its partners on the other topics were synchronised with other frames";
  } else {
    e.text += "no message on ";
    for (size_t k = 0; k < absent.size(); ++k) e.text += (k ? " or " : "") + absent[k];
    e.text += " within " + fixed(params_.max_interval, 3) + " s of it";
  }
  return e;
}

std::vector<FrameStreamMonitor::Event> FrameStreamMonitor::matched(const std::vector<double>& stamps) {
  std::vector<Event> events;
  for (size_t i = 0; i < streams_.size() && i < stamps.size(); ++i) {
    auto& pending = streams_[i].pending;
    for (auto& entry : pending) {
      if (entry.stamp == stamps[i]) entry.matched = true;
    }
    while (!pending.empty() && pending.front().stamp <= stamps[i]) {
      if (!pending.front().matched) events.push_back(unmatchedEvent(i, pending.front().stamp)), ++unmatched_;
      pending.pop_front();
    }
  }
  return events;
}

std::vector<FrameStreamMonitor::Event> FrameStreamMonitor::flush() {
  std::vector<Event> events;
  for (size_t i = 0; i < streams_.size(); ++i) {
    for (const auto& entry : streams_[i].pending) {
      if (!entry.matched) events.push_back(unmatchedEvent(i, entry.stamp)), ++unmatched_;
    }
    streams_[i].pending.clear();
  }
  return events;
}

bool WarningLimiter::allow(const std::string& key, double now, size_t* held_back) {
  State& s = states_[key];
  while (!s.times.empty() && now - s.times.front() > window_) s.times.pop_front();
  if (s.times.size() >= burst_) {
    ++s.held_back;
    return false;
  }
  s.times.push_back(now);
  if (held_back) *held_back = s.held_back;
  s.held_back = 0;
  return true;
}

}  // namespace kinect3d
