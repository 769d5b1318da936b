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
/// vertical(y, x) links (y, y+1); the last column / row is 0.
struct LinkWeights {
  cv::Mat horizontal, vertical;
};

/// Static guidance: exp(-|I_p - I_q| / sigma), 0 on links that touch a hole.
LinkWeights colorWeights(const cv::Mat& rgb, const cv::Mat& valid, double sigma) {
  const auto& table = expTable();
  const float inv_sigma = static_cast<float>(1.0 / sigma);
  LinkWeights w{cv::Mat::zeros(rgb.size(), CV_32F), cv::Mat::zeros(rgb.size(), CV_32F)};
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
  return w;
}

/// Dynamic guidance (Ham et al. 2018, Eq. 10's Welsch weight on the current estimate u): the static
/// weights times exp(-(u_p - u_q)^2 / (2 sigma^2)).
LinkWeights dynamicWeights(const LinkWeights& color, const cv::Mat& u, double sigma) {
  const auto& table = expTable();
  const float k = static_cast<float>(1.0 / (2.0 * sigma * sigma));
  LinkWeights w{color.horizontal.clone(), color.vertical.clone()};
  for (int y = 0; y < u.rows; ++y) {
    const float* p = u.ptr<float>(y);
    const float* p_next = u.ptr<float>(std::min(y + 1, u.rows - 1));
    float* wh = w.horizontal.ptr<float>(y);
    float* wv = w.vertical.ptr<float>(y);
    for (int x = 0; x < u.cols; ++x) {
      if (x + 1 < u.cols) {
        const float d = p[x + 1] - p[x];
        wh[x] *= expNeg(table, d * d * k);
      }
      const float d = p_next[x] - p[x];
      wv[x] *= expNeg(table, d * d * k);
    }
  }
  return w;
}

// The separable WLS solver of Min et al. 2014 (Eqs. 6-8): each pass solves (I + lambda_t A_w) x = b
// along every row, then along every column, a tridiagonal system by the Thomas algorithm. Written by
// hand because cv::ximgproc::fastGlobalSmootherFilter derives its weights from an 8-bit guide alone,
// and this solve needs arbitrary weights (colour x current depth x holes) and a slope right-hand side.
// Row systems are solved as column systems of the transposed image: the Thomas recursion is serial
// along a line, so running it across many lines at once is what lets it vectorise.

/// Column systems for one or two right-hand sides sharing the matrix (b2 may be null), swept row by
/// row so the inner loop runs along memory (and vectorises); wv(y, x) links (y, x) and (y + 1, x).
void solveCols(const cv::Mat& wv, float lambda, cv::Mat& b1, cv::Mat* b2) {
  const int rows = b1.rows, cols = b1.cols;
  cv::Mat c_prime(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    const float* w_up = y ? wv.ptr<float>(y - 1) : nullptr;
    const float* w_down = wv.ptr<float>(y);
    const bool last = y + 1 == rows;
    float* cp = c_prime.ptr<float>(y);
    const float* cp_up = y ? c_prime.ptr<float>(y - 1) : nullptr;
    float* x1 = b1.ptr<float>(y);
    const float* x1_up = y ? b1.ptr<float>(y - 1) : nullptr;
    float* x2 = b2 ? b2->ptr<float>(y) : nullptr;
    const float* x2_up = (b2 && y) ? b2->ptr<float>(y - 1) : nullptr;
    for (int x = 0; x < cols; ++x) {
      const float wu = y ? w_up[x] : 0.f;
      const float wd = last ? 0.f : w_down[x];
      const float a = -lambda * wu;
      const float inv = 1.f / (1.f + lambda * (wu + wd) - (y ? a * cp_up[x] : 0.f));
      cp[x] = -lambda * wd * inv;
      x1[x] = (x1[x] - (y ? a * x1_up[x] : 0.f)) * inv;
      if (x2) x2[x] = (x2[x] - (y ? a * x2_up[x] : 0.f)) * inv;
    }
  }
  for (int y = rows - 2; y >= 0; --y) {
    const float* cp = c_prime.ptr<float>(y);
    float* x1 = b1.ptr<float>(y);
    const float* x1_down = b1.ptr<float>(y + 1);
    for (int x = 0; x < cols; ++x) x1[x] -= cp[x] * x1_down[x];
    if (b2) {
      float* x2 = b2->ptr<float>(y);
      const float* x2_down = b2->ptr<float>(y + 1);
      for (int x = 0; x < cols; ++x) x2[x] -= cp[x] * x2_down[x];
    }
  }
}

/// lambda_t of pass t (Min et al. 2014, Eq. 9): the passes together act as one solve with lambda.
float passLambda(double lambda, int t, int passes) {
  return static_cast<float>(1.5 * lambda * std::pow(4.0, passes - t - 1) / (std::pow(4.0, passes) - 1.0));
}

/// Link weights with the horizontal ones transposed, ready for the column solver.
struct SolverWeights {
  cv::Mat horizontal_t, vertical;
  explicit SolverWeights(const LinkWeights& w) : vertical(w.vertical) { cv::transpose(w.horizontal, horizontal_t); }
};

/// Adds lambda (w_{i-1} g_{i-1} - w_i g_i) along the columns of u: the slope term's right-hand side.
void addSlopeFlux(const cv::Mat& w, const cv::Mat& g, float lambda, cv::Mat& u) {
  for (int y = 0; y < u.rows; ++y) {
    const float* wc = w.ptr<float>(y);
    const float* gc = g.ptr<float>(y);
    const float* wu = y ? w.ptr<float>(y - 1) : nullptr;
    const float* gu = y ? g.ptr<float>(y - 1) : nullptr;
    float* pu = u.ptr<float>(y);
    for (int x = 0; x < u.cols; ++x) pu[x] += lambda * ((y ? wu[x] * gu[x] : 0.f) - wc[x] * gc[x]);
  }
}

/// argmin_u sum (u - data)^2 + lambda sum w_pq (u_p - u_q - g_pq)^2, g = slope (null = 0).
cv::Mat solveWls(const cv::Mat& data, const SolverWeights& w, double lambda, int passes,
                 const SolverWeights* slope = nullptr) {
  cv::Mat u = data.clone(), u_t;
  for (int t = 0; t < passes; ++t) {
    const float lt = passLambda(lambda, t, passes);
    cv::transpose(u, u_t);
    if (slope) addSlopeFlux(w.horizontal_t, slope->horizontal_t, lt, u_t);
    solveCols(w.horizontal_t, lt, u_t, nullptr);
    cv::transpose(u_t, u);
    if (slope) addSlopeFlux(w.vertical, slope->vertical, lt, u);
    solveCols(w.vertical, lt, u, nullptr);
  }
  return u;
}

/// Normalised WLS: S(conf * data) / S(conf), i.e. data weighted by conf (Min et al. 2014, Eq. 11).
cv::Mat solveWlsWeighted(const cv::Mat& data, const cv::Mat& conf, const SolverWeights& w, double lambda, int passes) {
  cv::Mat num = data.mul(conf), den = conf.clone(), num_t, den_t;
  for (int t = 0; t < passes; ++t) {
    const float lt = passLambda(lambda, t, passes);
    cv::transpose(num, num_t);
    cv::transpose(den, den_t);
    solveCols(w.horizontal_t, lt, num_t, &den_t);
    cv::transpose(num_t, num);
    cv::transpose(den_t, den);
    solveCols(w.vertical, lt, num, &den);
  }
  cv::Mat safe_den = cv::max(den, 1e-6f);
  return num / safe_den;
}

/// Slopes of u along the links, averaged along the same weights with the link weight as confidence,
/// so the slopes of links across depth edges (weight ~0) do not leak into the surfaces around them.
LinkWeights smoothedSlopes(const cv::Mat& u, const LinkWeights& w, const SolverWeights& sw, double lambda, int passes) {
  cv::Mat gh = cv::Mat::zeros(u.size(), CV_32F), gv = cv::Mat::zeros(u.size(), CV_32F);
  cv::subtract(u.colRange(1, u.cols), u.colRange(0, u.cols - 1), gh.colRange(0, u.cols - 1));
  cv::subtract(u.rowRange(1, u.rows), u.rowRange(0, u.rows - 1), gv.rowRange(0, u.rows - 1));
  return {solveWlsWeighted(gh, w.horizontal + 1e-4f, sw, lambda, passes),
          solveWlsWeighted(gv, w.vertical + 1e-4f, sw, lambda, passes)};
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

/// Colour- and distance-weighted median of u over a (2r+1)^2 window at each band pixel.
void edgeBandMedian(const cv::Mat& rgb, const cv::Mat& valid, const cv::Mat& band, int radius, double color_sigma,
                    cv::Mat& u) {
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
    for (int x = 0; x < u.cols; ++x) {
      if (!b[x] || !valid.at<uchar>(y, x)) continue;
      const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
      samples.clear();
      float total = 0.f;
      for (int dy = -radius; dy <= radius; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= u.rows) continue;
        const auto* c_row = rgb.ptr<cv::Vec3b>(yy);
        const float* s_row = source.ptr<float>(yy);
        const uchar* v_row = valid.ptr<uchar>(yy);
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= u.cols || !v_row[xx]) continue;
          const float d = colorDistance(c, c_row[xx]);
          const float w = spatial[(dy + radius) * side + dx + radius] * expNeg(table, d * d * k_color);
          samples.emplace_back(s_row[xx], w);
          total += w;
        }
      }
      std::sort(samples.begin(), samples.end());
      float acc = 0.f;
      for (const auto& s : samples) {
        acc += s.second;
        if (acc >= 0.5f * total) {
          u.at<float>(y, x) = s.first;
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
      double depth_sigma = p.depth_sigma;
      if (depth_sigma <= 0.0) depth_sigma = p.depth_sigma_per_noise * estimateNoiseSigma(depth_lr, valid_lr);
      const LinkWeights color = colorWeights(rgb_hr, valid, p.color_sigma);
      u = solveWls(bicubic, SolverWeights(color), p.lambda, p.solver_passes);
      if (depth_sigma > 0.0) {
        for (int it = 0; it < p.reweighting_iterations; ++it) {
          const LinkWeights w = dynamicWeights(color, u, depth_sigma);
          const SolverWeights sw(w);
          u = solveWls(bicubic, sw, p.lambda, p.solver_passes);
          if (it + 1 == p.reweighting_iterations && p.slope_lambda > 0.0) {
            const SolverWeights slopes(smoothedSlopes(u, w, sw, p.slope_lambda, p.solver_passes));
            u = solveWls(bicubic, sw, p.lambda, p.solver_passes, &slopes);
          }
        }
      }
      if (!depth_edges_lr.empty() && p.edge_median_radius > 0) {
        cv::Mat band;
        cv::resize(depth_edges_lr, band, hr_size, 0, 0, cv::INTER_NEAREST);
        if (p.edge_band_radius > 0) {
          const int side = 2 * p.edge_band_radius + 1;
          cv::dilate(band, band, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
        }
        edgeBandMedian(rgb_hr, valid, band, p.edge_median_radius, p.edge_median_color_sigma, u);
      }
      break;
    }
  }

  // Range of the valid low-resolution neighbours (3x3 around the nearest sample), holes as +-inf.
  cv::Mat lo = depth_lr.clone(), hi = depth_lr.clone();
  lo.setTo(std::numeric_limits<float>::infinity(), valid_lr == 0);
  hi.setTo(-std::numeric_limits<float>::infinity(), valid_lr == 0);
  cv::erode(lo, lo, cv::Mat());
  cv::dilate(hi, hi, cv::Mat());
  cv::resize(lo, lo, hr_size, 0, 0, cv::INTER_NEAREST);
  cv::resize(hi, hi, hr_size, 0, 0, cv::INTER_NEAREST);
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
