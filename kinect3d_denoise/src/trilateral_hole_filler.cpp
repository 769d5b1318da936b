#include "kinect3d_denoise/trilateral_hole_filler.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

/// Max-priority queue over a fraction in [0, 1], quantised into buckets (O(1) push and pop, which a
/// binary heap with ~50 re-keys per filled pixel is not). Stale entries are skipped by the caller
/// through a per-pixel stamp. FIFO within a bucket, so equal-priority pixels fill breadth-first.
class BucketQueue {
 public:
  static constexpr int kBuckets = 1024;
  BucketQueue() : buckets_(kBuckets), heads_(kBuckets, 0) {}
  void push(double fraction, int index, uint32_t stamp) {
    const int b = std::clamp(static_cast<int>(fraction * (kBuckets - 1) + 0.5), 0, kBuckets - 1);
    buckets_[b].push_back({index, stamp});
    top_ = std::max(top_, b);
  }
  bool pop(int* index, uint32_t* stamp) {
    while (top_ >= 0) {
      auto& bucket = buckets_[top_];
      size_t& head = heads_[top_];
      if (head < bucket.size()) {
        *index = bucket[head].index;
        *stamp = bucket[head].stamp;
        ++head;
        return true;
      }
      bucket.clear();
      head = 0;
      --top_;
    }
    return false;
  }

 private:
  struct Entry {
    int index;
    uint32_t stamp;
  };
  std::vector<std::vector<Entry>> buckets_;
  std::vector<size_t> heads_;
  int top_ = -1;
};

}  // namespace

void TrilateralHoleFiller::compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& edges, cv::Mat& filled,
                                   const cv::Mat& fill_region) const {
  const TrilateralHoleFillerParams& p = params_;
  if (depth_m.empty() || depth_m.type() != CV_32FC1)
    throw InputError("trilateral hole filling: depth must be CV_32FC1");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size()))
    throw InputError("trilateral hole filling: colour image must be CV_8UC3 of the depth image's size");
  if (!edges.empty() && (edges.type() != CV_8UC1 || edges.size() != depth_m.size()))
    throw InputError("trilateral hole filling: edge image must be CV_8UC1 of the depth image's size");
  if (!fill_region.empty() && (fill_region.type() != CV_8UC1 || fill_region.size() != depth_m.size()))
    throw InputError("trilateral hole filling: fill region must be CV_8UC1 of the depth image's size");
  if (p.initial_window < 3 || p.initial_window % 2 == 0 || p.window_step < 2 || p.window_step % 2 != 0 ||
      p.max_window < p.initial_window)
    throw InputError("trilateral hole filling: windows must be odd, step even, max_window >= initial_window");

  const int cols = depth_m.cols, rows = depth_m.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  filled.create(depth_m.size(), CV_32FC1);
  for (int v = 0; v < rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* out = filled.ptr<float>(v);
    for (int u = 0; u < cols; ++u) out[u] = (std::isfinite(in[u]) && in[u] > 0.f) ? in[u] : nan;
  }

  const int r0 = p.initial_window / 2, r_max = p.max_window / 2, r_step = p.window_step / 2;
  TrilateralKernel kernel(p.kernel, r_max);
  kernel.setImages(rgb, edges);

  // Per-pixel bookkeeping of Algorithm 4.1. count = known pixels in the pixel's current window: kept
  // exact incrementally for every hole pixel within r0 of a newly filled pixel, which is exact for
  // pixels still at n = 7 and a lower bound for grown ones (recounted when popped).
  enum : uint8_t { kKnown = 0, kHole = 1, kDeferred = 2, kIgnored = 3 };
  const int total = cols * rows;
  std::vector<uint8_t> state(total, kKnown);
  std::vector<uint8_t> radius(total, static_cast<uint8_t>(r0));
  std::vector<int> count(total, 0);
  std::vector<uint32_t> stamp(total, 0);
  std::vector<uint8_t> known(total, 0);
  for (int v = 0; v < rows; ++v) {
    const float* d = filled.ptr<float>(v);
    const uint8_t* region = fill_region.empty() ? nullptr : fill_region.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      const int i = v * cols + u;
      known[i] = !std::isnan(d[u]);
      if (!known[i]) state[i] = (region && !region[u]) ? kIgnored : kHole;
    }
  }
  cv::Mat known_mat(rows, cols, CV_8UC1, known.data()), integral;
  cv::integral(known_mat, integral, CV_32S);
  auto window_area = [&](int u, int v, int r) {
    return (std::min(cols - 1, u + r) - std::max(0, u - r) + 1) * (std::min(rows - 1, v + r) - std::max(0, v - r) + 1);
  };
  auto count_window = [&](int u, int v, int r) {
    int n = 0;
    for (int y = std::max(0, v - r); y <= std::min(rows - 1, v + r); ++y) {
      const uint8_t* k = &known[y * cols];
      for (int x = std::max(0, u - r); x <= std::min(cols - 1, u + r); ++x) n += k[x];
    }
    return n;
  };
  auto fraction = [&](int i) {
    const int u = i % cols, v = i / cols;
    return double(count[i]) / window_area(u, v, radius[i]);
  };

  // Initialization: every hole pixel into Q, decreasing order of the known fraction of its 7x7 window.
  BucketQueue queue;
  for (int i = 0; i < total; ++i) {
    if (state[i] != kHole) continue;
    const int u = i % cols, v = i / cols;
    const int x0 = std::max(0, u - r0), x1 = std::min(cols, u + r0 + 1);
    const int y0 = std::max(0, v - r0), y1 = std::min(rows, v + r0 + 1);
    count[i] =
        integral.at<int>(y1, x1) - integral.at<int>(y0, x1) - integral.at<int>(y1, x0) + integral.at<int>(y0, x0);
    queue.push(fraction(i), i, stamp[i]);
  }

  auto on_filled = [&](int i) {
    const int u = i % cols, v = i / cols;
    known[i] = 1;
    state[i] = kKnown;
    for (int y = std::max(0, v - r0); y <= std::min(rows - 1, v + r0); ++y) {
      for (int x = std::max(0, u - r0); x <= std::min(cols - 1, u + r0); ++x) {
        const int j = y * cols + x;
        if (state[j] == kHole) {
          ++count[j];
          queue.push(fraction(j), j, ++stamp[j]);
        } else if (state[j] == kDeferred && std::abs(x - u) <= 1 && std::abs(y - v) <= 1) {
          state[j] = kHole;  // a same-side neighbour may now exist
          count[j] = count_window(x, y, radius[j]);
          queue.push(fraction(j), j, ++stamp[j]);
        }
      }
    }
  };

  // Phase 0 is Algorithm 4.1. A pixel whose window holds no known pixel on its side of the edges
  // waits (deferred) for a neighbour to be filled; phase 1 fills the pixels no neighbour ever
  // reached (a region closed by edges with no depth inside) from whatever is nearest, f_s only.
  TrilateralKernel::Sums sums;
  for (int phase = 0; phase < 2; ++phase) {
    if (phase == 1) {
      bool any = false;
      for (int i = 0; i < total; ++i)
        if (state[i] == kDeferred) {
          state[i] = kHole;
          count[i] = count_window(i % cols, i / cols, radius[i]);
          queue.push(fraction(i), i, ++stamp[i]);
          any = true;
        }
      if (!any) break;
    }
    int i;
    uint32_t s;
    while (queue.pop(&i, &s)) {
      if (state[i] != kHole || s != stamp[i]) continue;
      const int u = i % cols, v = i / cols;
      int r = radius[i];
      if (r > r0) count[i] = count_window(u, v, r);  // grown: the incremental count is a lower bound
      if (double(count[i]) < p.min_known_fraction * window_area(u, v, r) && r < r_max) {
        // Algorithm 4.1: num < 80% -> n <- n + 2, push p back into Q.
        const int r_new = std::min(r_max, r + r_step);
        count[i] = count_window(u, v, r_new);
        radius[i] = static_cast<uint8_t>(r_new);
        queue.push(fraction(i), i, ++stamp[i]);
        continue;
      }
      kernel.evaluate(filled, u, v, r, &sums);  // Eq. 4.8
      int terms = -1;
      if (sums.weight[0] > 0.0)
        terms = 0;
      else if (sums.weight[1] > 0.0)
        terms = 1;  // no known pixel of similar colour: keep the edge kernel, drop f_i
      else if (r < r_max) {
        // Only pixels across an edge are known here: grow the window as Algorithm 4.1 would.
        radius[i] = static_cast<uint8_t>(std::min(r_max, r + r_step));
        count[i] = count_window(u, v, radius[i]);
        queue.push(fraction(i), i, ++stamp[i]);
        continue;
      } else if (phase == 1 && sums.weight[2] > 0.0) {
        terms = 2;
      }
      if (terms < 0) {
        state[i] = kDeferred;
        continue;
      }
      filled.ptr<float>(v)[u] = static_cast<float>(sums.value[terms] / sums.weight[terms]);
      on_filled(i);
    }
  }
}

}  // namespace kinect3d
