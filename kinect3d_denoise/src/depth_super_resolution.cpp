#include "kinect3d_denoise/depth_super_resolution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

inline bool isValidDepth(float z) { return z > 0.f && std::isfinite(z); }

// exp(-x) tabulated at 1/kLutScale steps up to kLutMax: the weights below are evaluated millions of
// times per frame and a table keeps the whole solve within the 50 ms budget on one core.
constexpr float kLutScale = 64.f;
constexpr float kLutMax = 24.f;

const std::vector<float>& expTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(static_cast<size_t>(kLutMax * kLutScale) + 2);
    for (size_t i = 0; i < t.size(); ++i) t[i] = std::exp(-static_cast<float>(i) / kLutScale);
    t.back() = 0.f;
    return t;
  }();
  return table;
}

inline float expNeg(const std::vector<float>& table, float x) {
  return x >= kLutMax ? 0.f : table[static_cast<size_t>(x * kLutScale + 0.5f)];
}

inline float colorDistance(const cv::Vec3b& a, const cv::Vec3b& b) {
  const int d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return std::sqrt(static_cast<float>(d0 * d0 + d1 * d1 + d2 * d2));
}

/// Pixel-pair weights of the WLS on the high-resolution grid: horizontal(y, x) links (x, x+1),
/// vertical(y, x) links (y, y+1); the last column / row is 0. The horizontal weights are also kept
/// transposed (see solveColumns).
struct LinkWeights {
  cv::Mat horizontal, vertical, horizontal_t;
  void transposeHorizontal() { cv::transpose(horizontal, horizontal_t); }
};

/// Static guidance: exp(-|I_p - I_q| / sigma), 0 on links that touch a hole.
void colorWeights(const cv::Mat& rgb, const cv::Mat& valid, double sigma, LinkWeights& w) {
  const auto& table = expTable();
  const float inv_sigma = static_cast<float>(1.0 / sigma);
  w.horizontal.create(rgb.size(), CV_32F);
  w.vertical.create(rgb.size(), CV_32F);
  w.horizontal.setTo(0.f);
  w.vertical.setTo(0.f);
  for (int y = 0; y < rgb.rows; ++y) {
    const auto* c = rgb.ptr<cv::Vec3b>(y);
    const auto* c_next = rgb.ptr<cv::Vec3b>(std::min(y + 1, rgb.rows - 1));
    const uchar* v = valid.ptr<uchar>(y);
    const uchar* v_next = valid.ptr<uchar>(std::min(y + 1, rgb.rows - 1));
    float* wh = w.horizontal.ptr<float>(y);
    float* wv = w.vertical.ptr<float>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      if (!v[x]) continue;
      if (x + 1 < rgb.cols && v[x + 1]) wh[x] = expNeg(table, colorDistance(c[x], c[x + 1]) * inv_sigma);
      if (y + 1 < rgb.rows && v_next[x]) wv[x] = expNeg(table, colorDistance(c[x], c_next[x]) * inv_sigma);
    }
  }
  w.transposeHorizontal();
}

/// 1 on links between valid pixels, 0 on links that touch a hole.
void validLinks(const cv::Mat& valid, LinkWeights& w) {
  w.horizontal.create(valid.size(), CV_32F);
  w.vertical.create(valid.size(), CV_32F);
  w.horizontal.setTo(0.f);
  w.vertical.setTo(0.f);
  for (int y = 0; y < valid.rows; ++y) {
    const uchar* v = valid.ptr<uchar>(y);
    const uchar* v_next = valid.ptr<uchar>(std::min(y + 1, valid.rows - 1));
    float* wh = w.horizontal.ptr<float>(y);
    float* wv = w.vertical.ptr<float>(y);
    for (int x = 0; x < valid.cols; ++x) {
      if (!v[x]) continue;
      if (x + 1 < valid.cols && v[x + 1]) wh[x] = 1.f;
      if (y + 1 < valid.rows && v_next[x]) wv[x] = 1.f;
    }
  }
  w.transposeHorizontal();
}

/// Dynamic guidance (Ham et al. 2018: the Welsch penalty's weight on the current estimate u): the
/// static weights times exp(-(u_p - u_q)^2 / (2 sigma^2)).
void dynamicWeights(const LinkWeights& color, const cv::Mat& u, double sigma, LinkWeights& w) {
  const auto& table = expTable();
  const float k = static_cast<float>(1.0 / (2.0 * sigma * sigma));
  w.horizontal.create(u.size(), CV_32F);
  w.vertical.create(u.size(), CV_32F);
  for (int y = 0; y < u.rows; ++y) {
    const float* p = u.ptr<float>(y);
    const float* p_next = u.ptr<float>(std::min(y + 1, u.rows - 1));
    const float* ch = color.horizontal.ptr<float>(y);
    const float* cv_ = color.vertical.ptr<float>(y);
    float* wh = w.horizontal.ptr<float>(y);
    float* wv = w.vertical.ptr<float>(y);
    for (int x = 0; x < u.cols; ++x) {
      const float dh = x + 1 < u.cols ? p[x + 1] - p[x] : 0.f;
      const float dv = p_next[x] - p[x];
      wh[x] = ch[x] * expNeg(table, dh * dh * k);
      wv[x] = cv_[x] * expNeg(table, dv * dv * k);
    }
  }
  w.transposeHorizontal();
}

/// lambda_t of pass t (Min et al. 2014, Eq. 9): the passes together act as one solve with lambda.
float passLambda(double lambda, int t, int passes) {
  return static_cast<float>(1.5 * lambda * std::pow(4.0, passes - t - 1) / (std::pow(4.0, passes) - 1.0));
}

/// The separable WLS solver of Min et al. 2014 (Eqs. 6-9): each pass solves (I + lambda_t A_w) x = b
/// along every row, then along every column, a tridiagonal system by the Thomas algorithm. Written by
/// hand because cv::ximgproc::fastGlobalSmootherFilter derives its weights from an 8-bit guide alone,
/// and this solve needs arbitrary weights (colour x current depth x holes) and a slope right-hand side.
/// Row systems are solved as column systems of the transposed image: the Thomas recursion is serial
/// along a line, so running it across many lines at once is what lets it vectorise. The buffers are
/// kept between calls (one solver per thread): fresh multi-megabyte allocations page-fault, which
/// cost as much as the solve itself.
class WlsSolver {
 public:
  /// argmin_u sum (u - data)^2 + lambda sum w_pq (u_p - u_q - g_pq)^2, g = slope (null = 0).
  void solve(const cv::Mat& data, const LinkWeights& w, double lambda, int passes, const LinkWeights* slope, cv::Mat& u,
             const cv::Mat* conf = nullptr) {
    data.copyTo(u);
    if (conf) cv::transpose(*conf, conf_t_);
    for (int t = 0; t < passes; ++t) {
      const float lt = passLambda(lambda, t, passes);
      cv::transpose(u, u_t_);
      if (conf) cv::multiply(u_t_, conf_t_, u_t_);
      if (slope) addSlopeFlux(w.horizontal_t, slope->horizontal_t, lt, u_t_);
      solveColumns(w.horizontal_t, lt, u_t_, nullptr, conf ? &conf_t_ : nullptr);
      cv::transpose(u_t_, u);
      if (conf) cv::multiply(u, *conf, u);
      if (slope) addSlopeFlux(w.vertical, slope->vertical, lt, u);
      solveColumns(w.vertical, lt, u, nullptr, conf);
    }
  }

  /// Normalised WLS S(conf * data) / S(conf): data weighted by conf (Min et al. 2014, Eq. 11).
  void solveWeighted(const cv::Mat& data, const cv::Mat& conf, const LinkWeights& w, double lambda, int passes,
                     cv::Mat& u) {
    cv::multiply(data, conf, num_);
    conf.copyTo(den_);
    for (int t = 0; t < passes; ++t) {
      const float lt = passLambda(lambda, t, passes);
      cv::transpose(num_, u_t_);
      cv::transpose(den_, den_t_);
      solveColumns(w.horizontal_t, lt, u_t_, &den_t_);
      cv::transpose(u_t_, num_);
      cv::transpose(den_t_, den_);
      solveColumns(w.vertical, lt, num_, &den_);
    }
    u.create(data.size(), CV_32F);
    for (int y = 0; y < u.rows; ++y) {
      const float* n = num_.ptr<float>(y);
      const float* d = den_.ptr<float>(y);
      float* out = u.ptr<float>(y);
      for (int x = 0; x < u.cols; ++x) out[x] = n[x] / std::max(d[x], 1e-6f);
    }
  }

 private:
  /// Adds lambda (w_{i-1} g_{i-1} - w_i g_i) along the columns of u: the slope term's right-hand side.
  static void addSlopeFlux(const cv::Mat& w, const cv::Mat& g, float lambda, cv::Mat& u) {
    for (int y = 0; y < u.rows; ++y) {
      const float* wc = w.ptr<float>(y);
      const float* gc = g.ptr<float>(y);
      const float* wu = y ? w.ptr<float>(y - 1) : nullptr;
      const float* gu = y ? g.ptr<float>(y - 1) : nullptr;
      float* pu = u.ptr<float>(y);
      for (int x = 0; x < u.cols; ++x) pu[x] += lambda * ((y ? wu[x] * gu[x] : 0.f) - wc[x] * gc[x]);
    }
  }

  /// Forward elimination of one row of column systems (a free function so that the restrict-qualified
  /// arguments let the compiler vectorise it). cp = null: only the right-hand side.
  static void eliminateRow(int n, float lambda, const float* __restrict w_up, const float* __restrict w_down,
                           const float* __restrict dg, const float* __restrict cp_up, float* __restrict cp,
                           const float* __restrict x_up, float* __restrict x) {
    if (cp) {
      for (int i = 0; i < n; ++i) {
        const float a = -lambda * w_up[i];
        const float c = -lambda * w_down[i];
        const float inv = 1.f / (dg[i] - a - c - a * cp_up[i]);
        cp[i] = c * inv;
        x[i] = (x[i] - a * x_up[i]) * inv;
      }
    } else {
      for (int i = 0; i < n; ++i) {
        const float a = -lambda * w_up[i];
        const float c = -lambda * w_down[i];
        x[i] = (x[i] - a * x_up[i]) / (dg[i] - a - c - a * cp_up[i]);
      }
    }
  }

  /// Back substitution of one row: x -= cp * x_down.
  static void substituteRow(int n, const float* __restrict cp, const float* __restrict x_down, float* __restrict x) {
    for (int i = 0; i < n; ++i) x[i] -= cp[i] * x_down[i];
  }

  /// Column systems for one or two right-hand sides sharing the matrix (b2 may be null), swept row by
  /// row so the inner loop runs along memory; wv(y, x) links (y, x) and (y + 1, x).
  void solveColumns(const cv::Mat& wv, float lambda, cv::Mat& b1, cv::Mat* b2, const cv::Mat* diag = nullptr) {
    const int rows = b1.rows, cols = b1.cols;
    c_prime_.create(rows, cols, CV_32F);
    zeros_.assign(cols, 0.f);  // the row above the first: no link, no coefficient, no value
    ones_.assign(cols, 1.f);
    for (int y = 0; y < rows; ++y) {
      const float* dg = diag ? diag->ptr<float>(y) : ones_.data();
      const float* w_up = y ? wv.ptr<float>(y - 1) : zeros_.data();
      const float* w_down = y + 1 < rows ? wv.ptr<float>(y) : zeros_.data();
      const float* cp_up = y ? c_prime_.ptr<float>(y - 1) : zeros_.data();
      float* cp = c_prime_.ptr<float>(y);
      float* x1 = b1.ptr<float>(y);
      const float* x1_up = y ? b1.ptr<float>(y - 1) : zeros_.data();
      float* x2 = b2 ? b2->ptr<float>(y) : nullptr;
      const float* x2_up = b2 ? (y ? b2->ptr<float>(y - 1) : zeros_.data()) : nullptr;
      eliminateRow(cols, lambda, w_up, w_down, dg, cp_up, cp, x1_up, x1);
      if (x2) eliminateRow(cols, lambda, w_up, w_down, dg, cp_up, nullptr, x2_up, x2);
    }
    for (int y = rows - 2; y >= 0; --y) {
      substituteRow(cols, c_prime_.ptr<float>(y), b1.ptr<float>(y + 1), b1.ptr<float>(y));
      if (b2) substituteRow(cols, c_prime_.ptr<float>(y), b2->ptr<float>(y + 1), b2->ptr<float>(y));
    }
  }

  cv::Mat u_t_, c_prime_, num_, den_, den_t_, conf_t_;
  std::vector<float> zeros_, ones_;
};

/// Everything the edge-aware solve allocates, kept per thread between calls (see WlsSolver).
struct EdgeAwareWorkspace {
  WlsSolver solver;
  LinkWeights color, dynamic, slopes;
  LinkWeights valid_links, depth_only;
  cv::Mat slope_conf, band, conf, source_slope[2], u_slope[2];
};

/// Differences along the links: horizontal(y, x) = m(y, x+1) - m(y, x), vertical likewise; 0 at the end.
void linkDifferences(const cv::Mat& m, cv::Mat& horizontal, cv::Mat& vertical) {
  horizontal.create(m.size(), CV_32F);
  vertical.create(m.size(), CV_32F);
  horizontal.col(m.cols - 1).setTo(0.f);
  vertical.row(m.rows - 1).setTo(0.f);
  cv::Mat h = horizontal.colRange(0, m.cols - 1), v = vertical.rowRange(0, m.rows - 1);
  cv::subtract(m.colRange(1, m.cols), m.colRange(0, m.cols - 1), h);
  cv::subtract(m.rowRange(1, m.rows), m.rowRange(0, m.rows - 1), v);
}

/// The slope field g: the slopes of `source` along the links, averaged along the weights `smooth`
/// with confidence conf * exp(-(g_source - g_u)^2 / (2 outlier_sigma^2)), so the slopes of links
/// across depth edges (conf ~0), or that the current estimate u says are blurred edges, do not leak
/// into the surfaces around them.
void smoothedSlopes(const cv::Mat& source, const cv::Mat& u, const LinkWeights& smooth, const LinkWeights& conf,
                    double outlier_sigma, double lambda, int passes, EdgeAwareWorkspace& ws) {
  const auto& table = expTable();
  const float k = static_cast<float>(1.0 / (2.0 * outlier_sigma * outlier_sigma));
  linkDifferences(source, ws.source_slope[0], ws.source_slope[1]);
  linkDifferences(u, ws.u_slope[0], ws.u_slope[1]);
  for (int dir = 0; dir < 2; ++dir) {
    const cv::Mat& c = dir == 0 ? conf.horizontal : conf.vertical;
    ws.slope_conf.create(u.size(), CV_32F);
    for (int y = 0; y < u.rows; ++y) {
      const float* gs = ws.source_slope[dir].ptr<float>(y);
      const float* gu = ws.u_slope[dir].ptr<float>(y);
      const float* pc = c.ptr<float>(y);
      float* out = ws.slope_conf.ptr<float>(y);
      for (int x = 0; x < u.cols; ++x) {
        const float d = gs[x] - gu[x];
        out[x] = pc[x] * expNeg(table, d * d * k) + 1e-4f;
      }
    }
    ws.solver.solveWeighted(ws.source_slope[dir], ws.slope_conf, smooth, lambda, passes,
                            dir == 0 ? ws.slopes.horizontal : ws.slopes.vertical);
  }
  ws.slopes.transposeHorizontal();
}

/// Robust noise sigma of a depth image: 1.4826 MAD of neighbour differences / sqrt(2), falling back
/// to their RMS / sqrt(2) for quantised depth whose differences are mostly 0.
double estimateNoiseSigma(const cv::Mat& depth, const cv::Mat& valid) {
  std::vector<float> diffs;
  diffs.reserve(depth.total() * 2);
  double sum_sq = 0.0;
  for (int y = 0; y < depth.rows; ++y) {
    const float* p = depth.ptr<float>(y);
    const float* p_next = depth.ptr<float>(std::min(y + 1, depth.rows - 1));
    const uchar* v = valid.ptr<uchar>(y);
    const uchar* v_next = valid.ptr<uchar>(std::min(y + 1, depth.rows - 1));
    for (int x = 0; x < depth.cols; ++x) {
      if (!v[x]) continue;
      if (x + 1 < depth.cols && v[x + 1]) diffs.push_back(std::abs(p[x + 1] - p[x]));
      if (y + 1 < depth.rows && v_next[x]) diffs.push_back(std::abs(p_next[x] - p[x]));
    }
  }
  if (diffs.empty()) return 0.0;
  auto mid = diffs.begin() + diffs.size() / 2;
  std::nth_element(diffs.begin(), mid, diffs.end());
  const double mad_sigma = 1.4826 * *mid / std::sqrt(2.0);
  if (mad_sigma > 0.0) return mad_sigma;
  // Quantised depth: the RMS of the differences below the 90th percentile (edges excluded).
  auto p90 = diffs.begin() + diffs.size() * 9 / 10;
  std::nth_element(diffs.begin(), p90, diffs.end());
  size_t n = 0;
  for (auto it = diffs.begin(); it <= p90; ++it, ++n) sum_sq += double(*it) * *it;
  return std::sqrt(sum_sq / std::max<size_t>(n, 1) / 2.0);
}

/// Colour- and distance-weighted median, over the valid pixels outside the band in a (2r+1)^2 window,
/// of u at each band pixel: a band pixel takes a depth from a side of the edge, never from the band,
/// whose depths (and, with bicubic-upsampled colour, colours) mix both sides. Windows whose depths span
/// less than min_jump hold no depth edge (a flat stretch of the band): the median would only add the
/// bias of a median on a slope there, so they are left as solved.
void edgeBandMedian(const cv::Mat& rgb, const cv::Mat& valid, const cv::Mat& band, int radius, double color_sigma,
                    double min_jump, cv::Mat& u) {
  const auto& table = expTable();
  const float k_color = static_cast<float>(1.0 / (2.0 * color_sigma * color_sigma));
  const int side = 2 * radius + 1;
  std::vector<float> spatial(side * side);
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx)
      spatial[(dy + radius) * side + dx + radius] =
          std::exp(-static_cast<float>(dx * dx + dy * dy) / (2.f * radius * radius));
  const cv::Mat source = u.clone();
  std::vector<std::pair<float, float>> samples;
  samples.reserve(side * side);
  for (int y = 0; y < u.rows; ++y) {
    const uchar* b = band.ptr<uchar>(y);
    const uchar* v = valid.ptr<uchar>(y);
    const auto* c_centre = rgb.ptr<cv::Vec3b>(y);
    for (int x = 0; x < u.cols; ++x) {
      if (!b[x] || !v[x]) continue;
      const cv::Vec3b c = c_centre[x];
      samples.clear();
      float total = 0.f, lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (int dy = -radius; dy <= radius; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= u.rows) continue;
        const auto* c_row = rgb.ptr<cv::Vec3b>(yy);
        const float* s_row = source.ptr<float>(yy);
        const uchar* v_row = valid.ptr<uchar>(yy);
        const uchar* b_row = band.ptr<uchar>(yy);
        const float* w_row = &spatial[(dy + radius) * side + radius];
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= u.cols || !v_row[xx]) continue;
          if (b_row[xx]) continue;  // band depths may be interpolated across the edge (and so may its colours)
          const int d0 = c[0] - c_row[xx][0], d1 = c[1] - c_row[xx][1], d2 = c[2] - c_row[xx][2];
          const float w = w_row[dx] * expNeg(table, static_cast<float>(d0 * d0 + d1 * d1 + d2 * d2) * k_color);
          const float z = s_row[xx];
          samples.emplace_back(z, w);
          total += w;
          lo = std::min(lo, z);
          hi = std::max(hi, z);
        }
      }
      if (hi - lo < min_jump || samples.empty()) continue;
      std::sort(samples.begin(), samples.end());
      float acc = 0.f;
      for (const auto& sample : samples) {
        acc += sample.second;
        if (acc >= 0.5f * total) {
          u.at<float>(y, x) = sample.first;
          break;
        }
      }
    }
  }
}

/// Joint bilateral upsampling (Kopf et al. 2007, Eq. 2): each high-resolution pixel averages the valid
/// low-resolution samples around it, weighted by distance in the low-resolution grid and by colour
/// similarity between the pixel and the high-resolution pixel nearest the sample. Written by hand:
/// OpenCV has no JBU and pcl::BilateralUpsampling works on organized clouds at a fixed 2x of 640x480.
cv::Mat jointBilateralUpsample(const cv::Mat& rgb, const cv::Mat& depth_lr, const cv::Mat& valid_lr, int f,
                               const DepthSuperResolutionParams& p) {
  const auto& table = expTable();
  const float k_color = static_cast<float>(1.0 / (2.0 * p.jbu_color_sigma * p.jbu_color_sigma));
  const double k_spatial = 1.0 / (2.0 * p.jbu_spatial_sigma * p.jbu_spatial_sigma);
  const int r = p.jbu_radius, side = 2 * r + 1;
  // Spatial weights depend only on the pixel's phase within its low-resolution cell.
  std::vector<float> spatial(f * f * side * side);
  for (int py = 0; py < f; ++py)
    for (int px = 0; px < f; ++px)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const double ox = (px + 0.5) / f - 0.5 - dx, oy = (py + 0.5) / f - 0.5 - dy;
          spatial[((py * f + px) * side + dy + r) * side + dx + r] =
              static_cast<float>(std::exp(-(ox * ox + oy * oy) * k_spatial));
        }
  cv::Mat out(rgb.size(), CV_32F, cv::Scalar(kNaN));
  for (int y = 0; y < rgb.rows; ++y) {
    const int ly = y / f, py = y % f;
    for (int x = 0; x < rgb.cols; ++x) {
      const int lx = x / f, px = x % f;
      const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
      double sum = 0.0, total = 0.0;
      for (int dy = -r; dy <= r; ++dy) {
        const int sy = ly + dy;
        if (sy < 0 || sy >= depth_lr.rows) continue;
        for (int dx = -r; dx <= r; ++dx) {
          const int sx = lx + dx;
          if (sx < 0 || sx >= depth_lr.cols || !valid_lr.at<uchar>(sy, sx)) continue;
          const float d = colorDistance(c, rgb.at<cv::Vec3b>(sy * f + f / 2, sx * f + f / 2));
          const float w =
              spatial[((py * f + px) * side + dy + r) * side + dx + r] * expNeg(table, d * d * k_color) + 1e-12f;
          sum += w * depth_lr.at<float>(sy, sx);
          total += w;
        }
      }
      if (total > 0.0) out.at<float>(y, x) = static_cast<float>(sum / total);
    }
  }
  return out;
}

/// Holes of the low-resolution depth filled from their valid neighbours (repeated 3x3 means), only so
/// that bicubic interpolation has no NaN to spread; the filled values are masked out again afterwards.
cv::Mat fillForInterpolation(const cv::Mat& depth, const cv::Mat& valid) {
  cv::Mat filled = depth.clone();
  filled.setTo(0.f, valid == 0);
  cv::Mat known;
  valid.convertTo(known, CV_32F, 1.0 / 255.0);
  for (int it = 0; it < 64 && cv::countNonZero(known) < static_cast<int>(known.total()); ++it) {
    cv::Mat sum, count;
    cv::boxFilter(filled.mul(known), sum, CV_32F, cv::Size(3, 3), cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
    cv::boxFilter(known, count, CV_32F, cv::Size(3, 3), cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
    cv::Mat grow = (known == 0) & (count > 0);
    cv::Mat mean = sum / cv::max(count, 1e-6f);
    mean.copyTo(filled, grow);
    known.setTo(1.f, grow);
  }
  return filled;
}

}  // namespace

SuperResolutionMethod superResolutionMethodFromString(const std::string& name) {
  if (name == "edge") return SuperResolutionMethod::kEdgeAwareWls;
  if (name == "bicubic") return SuperResolutionMethod::kBicubic;
  if (name == "jbu") return SuperResolutionMethod::kJointBilateral;
  if (name == "guided") return SuperResolutionMethod::kGuidedFilter;
  throw InputError("unknown super-resolution method '" + name + "' (expected edge, bicubic, jbu or guided)");
}

std::string toString(SuperResolutionMethod method) {
  switch (method) {
    case SuperResolutionMethod::kEdgeAwareWls:
      return "edge";
    case SuperResolutionMethod::kBicubic:
      return "bicubic";
    case SuperResolutionMethod::kJointBilateral:
      return "jbu";
    case SuperResolutionMethod::kGuidedFilter:
      return "guided";
  }
  return "unknown";
}

std::vector<SuperResolutionParamRef> superResolutionParamTable(DepthSuperResolutionParams& p) {
  return {
      {"factor", "upsampling factor per side: 1 (pass through), 2 or 4", &p.factor},
      {"lambda", "edge: smoothness weight of the WLS", &p.lambda},
      {"color_sigma", "edge: static guidance, RGB distance (0-255) for weight 1/e", &p.color_sigma},
      {"depth_sigma", "edge: dynamic guidance sigma in depth units (0 = from the estimated noise)", &p.depth_sigma},
      {"depth_sigma_per_noise", "edge: automatic depth_sigma as this x the estimated noise sigma",
       &p.depth_sigma_per_noise},
      {"reweighting_iterations", "edge: majorise-minimise steps after the colour-only solve",
       &p.reweighting_iterations},
      {"solver_passes", "edge: passes T of the separable WLS solver", &p.solver_passes},
      {"slope_lambda", "edge: smoothing of the slope field (0 = no slope term)", &p.slope_lambda},
      {"slope_solve_lambda", "edge: smoothness weight of the slope-compensated solve", &p.slope_solve_lambda},
      {"slope_rounds", "edge: slope estimation rounds", &p.slope_rounds},
      {"slope_outlier_sigma_per_depth_sigma", "edge: data slopes off by more than this x depth_sigma are outliers",
       &p.slope_outlier_sigma_per_depth_sigma},
      {"slope_solver_passes", "edge: solver passes for the slope field", &p.slope_solver_passes},
      {"edge_band_radius_lr", "edge: depth-edge band radius, low-resolution px", &p.edge_band_radius_lr},
      {"edge_median_radius_lr", "edge: weighted-median radius in the band, low-resolution px",
       &p.edge_median_radius_lr},
      {"edge_min_jump_per_noise", "edge: band only where the low-res 3x3 depth range exceeds this x noise sigma",
       &p.edge_min_jump_per_noise},
      {"edge_data_weight", "edge: weight of the bicubic data inside the band (1 = as elsewhere)", &p.edge_data_weight},
      {"edge_median_min_jump_per_depth_sigma", "edge: band windows spanning less than this x depth_sigma are skipped",
       &p.edge_median_min_jump_per_depth_sigma},
      {"edge_median_color_sigma", "edge: colour sigma (0-255) of the weighted median", &p.edge_median_color_sigma},
      {"jbu_radius", "jbu: window radius, low-resolution px", &p.jbu_radius},
      {"jbu_spatial_sigma", "jbu: spatial sigma, low-resolution px", &p.jbu_spatial_sigma},
      {"jbu_color_sigma", "jbu: colour sigma (0-255)", &p.jbu_color_sigma},
      {"guided_radius", "guided: window radius, high-resolution px", &p.guided_radius},
      {"guided_eps", "guided: regularisation, colour (0-255) units squared", &p.guided_eps},
  };
}

cv::Mat superResolutionEdges(const cv::Mat& rgb_hr, const cv::Mat& depth_lr, const DepthEdgeParams& params) {
  cv::Mat rgb_lr = rgb_hr;
  if (rgb_hr.size() != depth_lr.size()) cv::resize(rgb_hr, rgb_lr, depth_lr.size(), 0, 0, cv::INTER_AREA);
  cv::Mat edges;
  DepthEdgeExtractor(params).compute(rgb_lr, depth_lr, edges);
  return edges;
}

void DepthSuperResolution::compute(const cv::Mat& rgb_hr, const cv::Mat& depth_lr, const cv::Mat& depth_edges_lr,
                                   cv::Mat& depth_hr) const {
  const DepthSuperResolutionParams& p = params_;
  const int f = p.factor;
  if (f != 1 && f != 2 && f != 4) {
    throw InputError("super-resolution factor must be 1, 2 or 4 (got " + std::to_string(f) + ")");
  }
  if (depth_lr.empty() || depth_lr.type() != CV_32FC1) {
    throw InputError("super-resolution: depth must be a non-empty CV_32FC1 image");
  }
  const cv::Size hr_size(depth_lr.cols * f, depth_lr.rows * f);
  const bool guided = p.method != SuperResolutionMethod::kBicubic;
  if (guided && (rgb_hr.type() != CV_8UC3 || rgb_hr.size() != hr_size)) {
    throw InputError("super-resolution: colour must be CV_8UC3 of " + std::to_string(hr_size.width) + "x" +
                     std::to_string(hr_size.height) + " (factor " + std::to_string(f) + " x the depth's size), got " +
                     std::to_string(rgb_hr.cols) + "x" + std::to_string(rgb_hr.rows));
  }
  if (!depth_edges_lr.empty() && (depth_edges_lr.type() != CV_8UC1 || depth_edges_lr.size() != depth_lr.size())) {
    throw InputError("super-resolution: depth edges must be CV_8UC1 of the depth's size");
  }

  cv::Mat valid_lr(depth_lr.size(), CV_8U);
  for (int y = 0; y < depth_lr.rows; ++y)
    for (int x = 0; x < depth_lr.cols; ++x) valid_lr.at<uchar>(y, x) = isValidDepth(depth_lr.at<float>(y, x)) ? 255 : 0;
  if (f == 1) {
    depth_hr = depth_lr.clone();
    depth_hr.setTo(kNaN, valid_lr == 0);
    return;
  }

  cv::Mat valid;
  cv::resize(valid_lr, valid, hr_size, 0, 0, cv::INTER_NEAREST);
  const cv::Mat filled = fillForInterpolation(depth_lr, valid_lr);
  cv::Mat bicubic;
  cv::resize(filled, bicubic, hr_size, 0, 0, cv::INTER_CUBIC);

  // Range of the valid low-resolution neighbours (3x3 around the nearest sample), holes as +-inf.
  cv::Mat lo = depth_lr.clone(), hi = depth_lr.clone();
  lo.setTo(std::numeric_limits<float>::infinity(), valid_lr == 0);
  hi.setTo(-std::numeric_limits<float>::infinity(), valid_lr == 0);
  cv::erode(lo, lo, cv::Mat());
  cv::dilate(hi, hi, cv::Mat());
  cv::Mat lo_lr = lo, hi_lr = hi;
  cv::resize(lo_lr, lo, hr_size, 0, 0, cv::INTER_NEAREST);
  cv::resize(hi_lr, hi, hr_size, 0, 0, cv::INTER_NEAREST);

  cv::Mat u;
  switch (p.method) {
    case SuperResolutionMethod::kBicubic:
      u = bicubic;
      break;
    case SuperResolutionMethod::kGuidedFilter:
      cv::ximgproc::guidedFilter(rgb_hr, bicubic, u, p.guided_radius, p.guided_eps);
      break;
    case SuperResolutionMethod::kJointBilateral:
      u = jointBilateralUpsample(rgb_hr, depth_lr, valid_lr, f, p);
      break;
    case SuperResolutionMethod::kEdgeAwareWls: {
      thread_local EdgeAwareWorkspace ws;
      const double noise_sigma = estimateNoiseSigma(depth_lr, valid_lr);
      double depth_sigma = p.depth_sigma;
      if (depth_sigma <= 0.0) depth_sigma = p.depth_sigma_per_noise * noise_sigma;
      const int band_radius = static_cast<int>(std::lround(p.edge_band_radius_lr * f));
      const int median_radius = static_cast<int>(std::lround(p.edge_median_radius_lr * f));
      const bool have_band = !depth_edges_lr.empty();
      if (have_band) {
        cv::resize(depth_edges_lr, ws.band, hr_size, 0, 0, cv::INTER_NEAREST);
        if (band_radius > 0) {
          const int side = 2 * band_radius + 1;
          cv::dilate(ws.band, ws.band, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
        }
        // Only where the low-resolution depths around span a real discontinuity: the edge extractor's
        // thresholds are relative, so on a surface without edges it returns noise edges.
        const cv::Mat span = (hi - lo) > p.edge_min_jump_per_noise * noise_sigma;
        ws.band &= span;
      }
      // In the band the bicubic data interpolates across the edge: it weighs less, so the band is
      // filled along the weights from the sides the colour says it belongs to.
      const cv::Mat* conf = nullptr;
      if (have_band && p.edge_data_weight < 1.0) {
        ws.conf.create(hr_size, CV_32F);
        ws.conf.setTo(1.f);
        ws.conf.setTo(std::max(p.edge_data_weight, 1e-3), ws.band);
        conf = &ws.conf;
      }
      colorWeights(rgb_hr, valid, p.color_sigma, ws.color);
      ws.solver.solve(bicubic, ws.color, p.lambda, p.solver_passes, nullptr, u, conf);
      if (depth_sigma > 0.0) {
        for (int it = 0; it < p.reweighting_iterations; ++it) {
          dynamicWeights(ws.color, u, depth_sigma, ws.dynamic);
          ws.solver.solve(bicubic, ws.dynamic, p.lambda, p.solver_passes, nullptr, u, conf);
          if (it + 1 == p.reweighting_iterations && p.slope_lambda > 0.0) {
            // Slopes from the bicubic data, not from u: u is flattened near borders and texture edges
            // by the first-order prior, the data is not. Smoothed along depth-only weights, since a
            // surface's slope does not change at a texture edge.
            validLinks(valid, ws.valid_links);
            dynamicWeights(ws.valid_links, u, depth_sigma, ws.depth_only);
            for (int round = 0; round < p.slope_rounds; ++round) {
              smoothedSlopes(bicubic, u, ws.depth_only, ws.dynamic, p.slope_outlier_sigma_per_depth_sigma * depth_sigma,
                             p.slope_lambda, p.slope_solver_passes, ws);
              ws.solver.solve(bicubic, ws.dynamic, p.slope_solve_lambda, p.solver_passes, &ws.slopes, u, conf);
            }
          }
        }
      }
      if (have_band && median_radius > 0) {
        edgeBandMedian(rgb_hr, valid, ws.band, median_radius, p.edge_median_color_sigma,
                       p.edge_median_min_jump_per_depth_sigma * depth_sigma, u);
      }
      break;
    }
  }

  depth_hr.create(hr_size, CV_32F);
  for (int y = 0; y < hr_size.height; ++y) {
    const float* pu = u.ptr<float>(y);
    const float* pl = lo.ptr<float>(y);
    const float* ph = hi.ptr<float>(y);
    const uchar* pv = valid.ptr<uchar>(y);
    float* out = depth_hr.ptr<float>(y);
    for (int x = 0; x < hr_size.width; ++x) {
      out[x] = (pv[x] && std::isfinite(pu[x])) ? std::min(std::max(pu[x], pl[x]), ph[x]) : kNaN;
    }
  }
}

void DepthSuperResolution::compute(const RGBDFrame& frame_lr, const cv::Mat& depth_edges_lr,
                                   RGBDFrame& frame_hr) const {
  frame_lr.validate("super-resolution input frame");
  const int f = params_.factor;
  RGBDFrame out;
  out.stamp = frame_lr.stamp;
  out.view_id = frame_lr.view_id;
  out.steps = frame_lr.steps;
  if (f == 1) {
    out.rgb = frame_lr.rgb.clone();
    out.depth = frame_lr.depth.clone();
    out.mask = frame_lr.mask.clone();
    out.intrinsics = frame_lr.intrinsics;
    frame_hr = std::move(out);
    return;
  }
  const cv::Size hr_size(frame_lr.width() * f, frame_lr.height() * f);
  if (frame_lr.hasColor()) cv::resize(frame_lr.rgb, out.rgb, hr_size, 0, 0, cv::INTER_CUBIC);
  if (frame_lr.hasMask()) cv::resize(frame_lr.mask, out.mask, hr_size, 0, 0, cv::INTER_NEAREST);
  DepthSuperResolutionParams p = params_;
  if (!frame_lr.hasColor()) p.method = SuperResolutionMethod::kBicubic;
  DepthSuperResolution(p).compute(out.rgb, frame_lr.depth, depth_edges_lr, out.depth);
  out.intrinsics = frame_lr.intrinsics.scaled(f);
  out.steps.push_back("superres_x" + std::to_string(f) + "_" + toString(p.method));
  frame_hr = std::move(out);
}

}  // namespace kinect3d
