#include "kinect3d_capture/green_screen_segmenter.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

double hueDistance(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

/// Float HSV: H in [0, 360), S and V in [0, 1].
cv::Mat toHsv(const cv::Mat& rgb) {
  cv::Mat rgb_f, hsv;
  rgb.convertTo(rgb_f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(rgb_f, hsv, cv::COLOR_RGB2HSV);
  return hsv;
}

cv::Mat borderBand(const cv::Size& size, double width_fraction) {
  const int band = std::max(2, static_cast<int>(std::lround(width_fraction * std::min(size.width, size.height))));
  cv::Mat border(size, CV_8UC1, cv::Scalar(255));
  if (size.width > 2 * band && size.height > 2 * band) {
    border(cv::Rect(band, band, size.width - 2 * band, size.height - 2 * band)).setTo(0);
  }
  return border;
}

std::string percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.0f%%", 100.0 * f);
  return buf;
}

std::string degrees(double d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.0f deg", d);
  return buf;
}

}  // namespace

bool GreenScreenSegmenter::isObject(double h, double s, double v, double background_hue) const {
  const Parameters& p = parameters_;
  const bool background =
      hueDistance(h, background_hue) <= p.hue_tolerance && s >= p.min_saturation && s * v >= p.min_chroma;
  return !background;
}

bool GreenScreenSegmenter::estimateBackgroundHue(const cv::Mat& rgb, double* hue, double* support) const {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw InputError("green-screen segmentation: colour must be CV_8UC3 RGB");
  const Parameters& p = parameters_;
  const cv::Mat hsv = toHsv(rgb);
  const cv::Mat border = borderBand(rgb.size(), p.border_width);
  std::vector<int> histogram(360, 0);
  int border_pixels = 0;
  for (int v = 0; v < hsv.rows; ++v) {
    const cv::Vec3f* row = hsv.ptr<cv::Vec3f>(v);
    const uint8_t* b = border.ptr<uint8_t>(v);
    for (int u = 0; u < hsv.cols; ++u) {
      if (!b[u]) continue;
      ++border_pixels;
      const cv::Vec3f& px = row[u];
      if (px[1] >= p.min_saturation && px[1] * px[2] >= p.min_chroma) ++histogram[static_cast<int>(px[0]) % 360];
    }
  }
  // Densest window of width 2*dh (circular sliding sum over the 1-degree histogram).
  const int half = std::max(1, static_cast<int>(std::lround(p.hue_tolerance)));
  int best_count = -1, best_centre = 0;
  for (int c = 0; c < 360; ++c) {
    int count = 0;
    for (int k = -half; k <= half; ++k) count += histogram[(c + k + 360) % 360];
    if (count > best_count) best_count = count, best_centre = c;
  }
  // Circular mean of the hues in that window refines the centre below the bin width.
  double sx = 0, sy = 0;
  for (int k = -half; k <= half; ++k) {
    const int bin = (best_centre + k + 360) % 360;
    const double a = (bin + 0.5) * M_PI / 180.0;
    sx += histogram[bin] * std::cos(a);
    sy += histogram[bin] * std::sin(a);
  }
  double estimate = best_count > 0 ? std::atan2(sy, sx) * 180.0 / M_PI : best_centre;
  if (estimate < 0) estimate += 360.0;
  *hue = estimate;
  *support = border_pixels ? static_cast<double>(best_count) / border_pixels : 0.0;
  return *support >= p.min_border_support && estimate >= p.auto_hue_min && estimate <= p.auto_hue_max;
}

SegmentationResult GreenScreenSegmenter::computeMask(const cv::Mat& rgb, cv::Mat& mask) const {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw InputError("green-screen segmentation: colour must be CV_8UC3 RGB");
  const Parameters& p = parameters_;
  SegmentationResult result;
  mask.release();

  double hue = p.background_hue, support = 0;
  if (p.auto_hue) {
    if (!estimateBackgroundHue(rgb, &hue, &support)) {
      result.status = SegmentationStatus::kNoBackground;
      result.background_hue = hue;
      result.border_support = support;
      result.message = "no background found: the most common hue of the image border (" + degrees(hue) + ") covers " +
                       percent(support) + " of it (a screen needs " + percent(p.min_border_support) + " and a hue in " +
                       degrees(p.auto_hue_min) + " - " + degrees(p.auto_hue_max) +
                       "); is a green or blue screen behind the object?";
      return result;
    }
  }
  result.background_hue = hue;

  // alpha = f(h, s, v) per pixel.
  const cv::Mat hsv = toHsv(rgb);
  cv::Mat object(rgb.size(), CV_8UC1);
  int background_pixels = 0;
  for (int v = 0; v < hsv.rows; ++v) {
    const cv::Vec3f* row = hsv.ptr<cv::Vec3f>(v);
    uint8_t* o = object.ptr<uint8_t>(v);
    for (int u = 0; u < hsv.cols; ++u) {
      const bool is_object = isObject(row[u][0], row[u][1], row[u][2], hue);
      o[u] = is_object ? 255 : 0;
      background_pixels += !is_object;
    }
  }
  const cv::Mat border = borderBand(rgb.size(), p.border_width);
  const int border_pixels = cv::countNonZero(border);
  const int border_background = border_pixels - cv::countNonZero(object & border);
  result.border_support = border_pixels ? static_cast<double>(border_background) / border_pixels : 0.0;
  result.background_fraction = static_cast<double>(background_pixels) / object.total();
  if (result.border_support < p.min_border_support) {
    result.status = SegmentationStatus::kNoBackground;
    result.message = "no background found: " + percent(result.border_support) +
                     " of the image border has a hue within " + degrees(p.hue_tolerance) + " of " + degrees(hue) +
                     " (needs " + percent(p.min_border_support) + "); is the green screen behind the object?";
    return result;
  }

  if (p.close_radius > 0) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * p.close_radius + 1, 2 * p.close_radius + 1));
    cv::morphologyEx(object, object, cv::MORPH_CLOSE, kernel);
  }
  if (p.largest_component) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(object, labels, stats, centroids, 8, CV_32S);
    int best = 0, best_area = 0;
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area > best_area) best = i, best_area = area;
    }
    object = best > 0 ? (labels == best) : cv::Mat::zeros(object.size(), CV_8UC1);
  }
  result.object_pixels = cv::countNonZero(object);
  if (result.object_pixels < p.min_object_fraction * object.total()) {
    result.status = SegmentationStatus::kNoObject;
    result.message = "background found (" + percent(result.background_fraction) + " of the image, hue " + degrees(hue) +
                     ") but no object: the largest component has " + std::to_string(result.object_pixels) + " pixels";
    return result;
  }
  result.status = SegmentationStatus::kOk;
  result.message = "object of " + std::to_string(result.object_pixels) + " pixels (" +
                   percent(static_cast<double>(result.object_pixels) / object.total()) + ") against hue " +
                   degrees(hue);
  mask = object;
  return result;
}

SegmentationResult GreenScreenSegmenter::compute(const RGBDFrame& in, RGBDFrame& out) const {
  if (!in.hasColor())
    throw InputError("green-screen segmentation needs a colour image (view " + std::to_string(in.view_id) +
                     " has none)");
  cv::Mat mask;
  const SegmentationResult result = computeMask(in.rgb, mask);
  if (&out != &in) out = in;
  if (!result.ok()) return result;
  if (mask.size() != out.depth.size()) {
    throw InputError("green-screen segmentation: colour and depth of view " + std::to_string(in.view_id) +
                     " differ in size (frames must be registered)");
  }
  out.mask = mask;
  out.depth = out.depth.clone();
  out.depth.setTo(std::numeric_limits<float>::quiet_NaN(), mask == 0);
  out.steps.push_back("segmentation");
  return result;
}

double maskIoU(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) throw InputError("maskIoU: masks differ in size");
  const cv::Mat sa = a != 0, sb = b != 0;
  const int uni = cv::countNonZero(sa | sb);
  return uni == 0 ? 1.0 : static_cast<double>(cv::countNonZero(sa & sb)) / uni;
}

}  // namespace kinect3d
