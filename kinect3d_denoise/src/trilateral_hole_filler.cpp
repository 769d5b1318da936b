#include "kinect3d_denoise/trilateral_hole_filler.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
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
  void clear() {
    for (int b = 0; b < kBuckets; ++b) {
      buckets_[b].clear();
      heads_[b] = 0;
    }
    std::fill(std::begin(occupied_), std::end(occupied_), 0);
    top_word_ = 0;
  }
  void push(double fraction, int index, uint32_t stamp) {
    const int b = std::clamp(static_cast<int>(fraction * (kBuckets - 1) + 0.5), 0, kBuckets - 1);
    buckets_[b].push_back({index, stamp});
    occupied_[b >> 6] |= uint64_t(1) << (b & 63);
    top_word_ = std::max(top_word_, b >> 6);
  }
  bool pop(int* index, uint32_t* stamp) {
    // The highest non-empty bucket from a bitmap of occupied buckets: pops alternate between
    // high and low fractions, and walking down empty buckets one by one dominated the filler.
    for (int w = top_word_; w >= 0; --w, top_word_ = std::max(0, w)) {
      while (occupied_[w]) {
        const int b = w * 64 + 63 - __builtin_clzll(occupied_[w]);
        auto& bucket = buckets_[b];
        size_t& head = heads_[b];
        if (head < bucket.size()) {
          *index = bucket[head].index;
          *stamp = bucket[head].stamp;
          if (++head == bucket.size()) {
            bucket.clear();
            head = 0;
            occupied_[w] &= ~(uint64_t(1) << (b & 63));
          }
          return true;
        }
        occupied_[w] &= ~(uint64_t(1) << (b & 63));
      }
    }
    return false;
  }

 private:
  static constexpr int kWords = kBuckets / 64;
  struct Entry {
    int index;
    uint32_t stamp;
  };
  std::vector<std::vector<Entry>> buckets_;
  std::vector<size_t> heads_;
  uint64_t occupied_[kWords] = {};
  int top_word_ = 0;  ///< no bucket above this word is occupied
};

/// The known (valid or filled) mask as one bit per pixel, so the known count of a window row is a
/// popcount: counting an n x n window costs n word operations (n <= 64), which makes recounting on
/// every pop of Algorithm 4.1 cheap, and marking a filled pixel is one bit.
class KnownBits {
 public:
  /// All unknown, cols x rows.
  void reset(int cols, int rows) {
    cols_ = cols;
    words_ = (cols + 63) / 64;
    bits_.assign(size_t(words_) * rows, 0);
  }
  void set(int u, int v) { bits_[size_t(v) * words_ + (u >> 6)] |= uint64_t(1) << (u & 63); }
  bool test(int u, int v) const { return (bits_[size_t(v) * words_ + (u >> 6)] >> (u & 63)) & 1; }
  /// Known pixels in columns [x0, x1] of rows [y0, y1] (inclusive, inside the image).
  int count(int x0, int x1, int y0, int y1) const {
    int n = 0;
    const int w0 = x0 >> 6, w1 = x1 >> 6;
    const uint64_t first = ~uint64_t(0) << (x0 & 63);
    const uint64_t last = (x1 & 63) == 63 ? ~uint64_t(0) : ((uint64_t(1) << ((x1 & 63) + 1)) - 1);
    for (int y = y0; y <= y1; ++y) {
      const uint64_t* row = &bits_[size_t(y) * words_];
      if (w0 == w1) {
        n += __builtin_popcountll(row[w0] & first & last);
      } else {
        n += __builtin_popcountll(row[w0] & first) + __builtin_popcountll(row[w1] & last);
        for (int w = w0 + 1; w < w1; ++w) n += __builtin_popcountll(row[w]);
      }
    }
    return n;
  }

 private:
  int cols_ = 0, words_ = 0;
  std::vector<uint64_t> bits_;
};

}  // namespace

struct TrilateralHoleFiller::Buffers {
  std::vector<uint8_t> state, radius;
  std::vector<uint32_t> stamp;
  std::vector<int> count, cell_known, origin_cell;
  KnownBits known;
  BucketQueue queue;
  cv::Mat not_edge, cells;
  std::unique_ptr<TrilateralKernel> kernel;
};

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
  Buffers& b = buffers_.get();
  if (!b.kernel || !b.kernel->builtFor(p.kernel, r_max)) b.kernel = std::make_unique<TrilateralKernel>(p.kernel, r_max);
  TrilateralKernel& kernel = *b.kernel;
  kernel.setImages(rgb, edges);

  // Per-pixel bookkeeping of Algorithm 4.1: the pixel's current window half-size and a stamp that
  // invalidates its older queue entries when it is re-keyed.
  enum : uint8_t { kKnown = 0, kHole = 1, kDeferred = 2, kIgnored = 3 };
  const int total = cols * rows;
  std::vector<uint8_t>& state = b.state;
  state.assign(total, kKnown);
  std::vector<uint8_t>& radius = b.radius;
  radius.assign(total, static_cast<uint8_t>(r0));
  std::vector<uint32_t>& stamp = b.stamp;
  stamp.assign(total, 0);
  // Known pixels in each hole pixel's window as last counted, plus one per filled 8-neighbour since:
  // a lower bound (fills farther inside a grown window are not added), recounted when popped.
  std::vector<int>& count = b.count;
  count.assign(total, 0);
  KnownBits& known = b.known;
  known.reset(cols, rows);
  for (int v = 0; v < rows; ++v) {
    const float* d = filled.ptr<float>(v);
    const uint8_t* region = fill_region.empty() ? nullptr : fill_region.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      if (!std::isnan(d[u]))
        known.set(u, v);
      else
        state[v * cols + u] = (region && !region[u]) ? kIgnored : kHole;
    }
  }
  // Fraction of known pixels in the (clipped) window of half-size r at (u, v).
  auto window_area = [&](int u, int v, int r) {
    return (std::min(cols - 1, u + r) - std::max(0, u - r) + 1) * (std::min(rows - 1, v + r) - std::max(0, v - r) + 1);
  };
  // Recounts pixel i's window (exact) and returns its known fraction.
  auto recount = [&](int i) {
    const int u = i % cols, v = i / cols, r = radius[i];
    const int x0 = std::max(0, u - r), x1 = std::min(cols - 1, u + r);
    const int y0 = std::max(0, v - r), y1 = std::min(rows - 1, v + r);
    count[i] = known.count(x0, x1, y0, y1);
    return double(count[i]) / ((x1 - x0 + 1) * (y1 - y0 + 1));
  };

  // Cells: the 8-connected regions of non-edge pixels. A pixel q passes f_r of Eq. 4.9 only if the
  // path from p (or its surrogate) to q avoids edge pixels, so q lies in p's cell; while p's cell
  // holds no known pixel every f_r mean fails, and the sweep is skipped (the outcome is the same:
  // the window grows or p waits). Edge-dense hole regions (a textured registration border) are
  // mostly such cells, and their failing sweeps over the largest window were most of the work.
  cv::Mat& cells = b.cells;
  int cell_count = 1;
  if (!edges.empty()) {
    cv::compare(edges, 0, b.not_edge, cv::CMP_EQ);
    cell_count = cv::connectedComponents(b.not_edge, cells, 8, CV_32S);
  } else {
    cells.create(depth_m.size(), CV_32S);
    cells.setTo(1);
    cell_count = 2;
  }
  CV_Assert(cells.isContinuous());
  const int* cell = cells.ptr<int>();
  std::vector<int>& cell_known = b.cell_known;
  cell_known.assign(cell_count, 0);
  for (int j = 0; j < total; ++j)
    if (state[j] == kKnown && cell[j] > 0) ++cell_known[cell[j]];
  // The cell p's paths start in: p's, or for an edge pixel its surrogate p''s (Eq. 4.11); 0 when
  // p is an edge pixel without a non-edge neighbour (its paths start at p itself).
  std::vector<int>& origin_cell = b.origin_cell;  // of hole pixels, computed once
  origin_cell.resize(total);
  for (int j = 0; j < total; ++j) {
    if (state[j] == kKnown) continue;
    if (cell[j] != 0) {
      origin_cell[j] = cell[j];
    } else {
      const cv::Point s = kernel.surrogate(j % cols, j / cols);
      origin_cell[j] = cell[s.y * cols + s.x];
    }
  }
  auto originCell = [&](int j) { return origin_cell[j]; };
  auto cellMayReachKnown = [&](int j) {
    const int c = originCell(j);
    return c == 0 || cell_known[c] > 0;
  };
  int phase = 0;

  // Initialization: every hole pixel into Q, decreasing order of the known fraction of its window.
  BucketQueue& queue = b.queue;
  queue.clear();
  for (int i = 0; i < total; ++i)
    if (state[i] == kHole) queue.push(recount(i), i, stamp[i]);

  // A filled pixel raises the fraction of the pixels around it. Its 8 neighbours (the new rim of the
  // hole, the pixels that can be filled next) are re-keyed at once; farther pixels whose window also
  // gained keep an older, lower key and are recounted when popped. This keeps the perimeter-inward
  // order of Algorithm 4.1 at 8 queue operations per fill instead of n^2.
  auto on_filled = [&](int i) {
    const int u = i % cols, v = i / cols;
    known.set(u, v);
    state[i] = kKnown;
    for (int y = std::max(0, v - 1); y <= std::min(rows - 1, v + 1); ++y) {
      for (int x = std::max(0, u - 1); x <= std::min(cols - 1, u + 1); ++x) {
        const int j = y * cols + x;
        // A waiting pixel may now have a pixel on its side of the edges: in phase 0 only if the
        // new one is in the cell its paths start in (no other can pass f_r); in phase 1 any.
        // (An edge pixel, cell 0, supports no one.)
        if (state[j] == kDeferred && (phase == 1 || originCell(j) == 0 || originCell(j) == cell[i])) state[j] = kHole;
        if (state[j] == kHole) queue.push(double(++count[j]) / window_area(x, y, radius[j]), j, ++stamp[j]);
      }
    }
  };

  // Phase 0 is Algorithm 4.1. A pixel whose window holds no known pixel on its side of the edges
  // waits (deferred) for a neighbour to be filled; phase 1 fills the pixels no neighbour ever
  // reached (a region closed by edges with no depth inside) from the nearest pixels of similar
  // colour whichever side they are on (f_s f_i), or failing that the nearest (f_s); the rest of
  // such a region then fills from these with the full kernel.
  for (; phase < 2; ++phase) {
    if (phase == 1) {
      bool any = false;
      for (int i = 0; i < total; ++i)
        if (state[i] == kDeferred) {
          state[i] = kHole;
          queue.push(recount(i), i, ++stamp[i]);
          any = true;
        }
      if (!any) break;
    }
    int i;
    uint32_t s;
    while (queue.pop(&i, &s)) {
      if (state[i] != kHole || s != stamp[i]) continue;
      const int u = i % cols, v = i / cols;
      const int r = radius[i];
      double fraction = recount(i);
      if (fraction < p.min_known_fraction && r < r_max) {
        // Algorithm 4.1: num < 80% -> n <- n + 2, push p back into Q. The pixel is pushed back
        // once, with the first n that reaches 80% (or the largest): nothing is filled between the
        // steps, so each intermediate n would only be popped and grown again.
        do {
          radius[i] = static_cast<uint8_t>(std::min(r_max, radius[i] + r_step));
          fraction = recount(i);
        } while (fraction < p.min_known_fraction && radius[i] < r_max);
        queue.push(fraction, i, ++stamp[i]);
        continue;
      }
      // Eq. 4.8. With no known pixel of similar colour in the window, keep the edge kernel and drop
      // f_i (growing the window for colour instead costs up to five sweeps per pixel and measured no
      // better); with nothing on p's side of the edges, grow the window as Algorithm 4.1 does for too
      // few known pixels, and at the largest window wait for a neighbour (deferred).
      float value = 0.f;
      if (!cellMayReachKnown(i) || !kernel.weightedMean(filled, u, v, r, TrilateralTerms::kAllElseNoColor, &value)) {
        if (r < r_max) {
          radius[i] = static_cast<uint8_t>(std::min(r_max, r + r_step));
          queue.push(recount(i), i, ++stamp[i]);
          continue;
        }
        if (phase == 0 || (!kernel.weightedMean(filled, u, v, r, TrilateralTerms::kColorOnly, &value) &&
                           !kernel.weightedMean(filled, u, v, r, TrilateralTerms::kSpatialOnly, &value))) {
          state[i] = kDeferred;
          continue;
        }
      }
      filled.ptr<float>(v)[u] = value;
      if (cell[i] > 0) ++cell_known[cell[i]];
      on_filled(i);
    }
  }
}

}  // namespace kinect3d
