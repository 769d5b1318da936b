#include "kinect3d_registration/sift_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include <opencv2/imgproc.hpp>

namespace kinect3d {

namespace {
/// Offset (pixels, x and y) of OpenCV SIFT's reported keypoints from their true position (see extract).
constexpr float kSiftDoubledOctaveOffsetPx = 0.25f;

/// Features built by hand (tests, moved keypoints) may come without incidence: facing the camera.
double incidenceOf(const SiftFeatures& features, size_t i) {
  return i < features.incidence.size() ? features.incidence[i] : 1.0;
}
}  // namespace

void FeatureMatches::clear() {
  source.clear();
  target.clear();
  sigma.clear();
  source_keypoint.clear();
  target_keypoint.clear();
}

void FeatureMatches::select(const std::vector<int>& indices) {
  FeatureMatches kept;
  for (int i : indices) {
    kept.source.push_back(source[i]);
    kept.target.push_back(target[i]);
    kept.sigma.push_back(sigma[i]);
    kept.source_keypoint.push_back(source_keypoint[i]);
    kept.target_keypoint.push_back(target_keypoint[i]);
  }
  *this = std::move(kept);
}

SiftFeatureMatcher::SiftFeatureMatcher(const SiftMatcherParameters& parameters)
    : parameters_(parameters),
      sift_(cv::SIFT::create(parameters.max_features, parameters.octave_layers, parameters.contrast_threshold,
                             parameters.edge_threshold, parameters.sigma)) {}

double SiftFeatureMatcher::localisationScale(const SiftFeatures& features, size_t i) const {
  // OpenCV's keypoint size is the diameter 2 sigma of its scale in the input image's pixels: 2 sigma_0
  // at the first octave of the input resolution. Keypoints of Lowe's doubled octave (smaller) are no
  // better located than the input pixels that carry them; a keypoint of octave o is localised on a grid
  // 2^o pixels wide. Measured on the simulated bunny (ideal sensor, 45 views, pairs at the true poses):
  // the mean sideways error of a pair grows from +0.03 mm (size < 3 px) to +0.45 mm (8-12 px) and
  // +1-2 mm (> 12 px), along the turn, in every view: the blob of a large keypoint on a curved, shaded
  // surface is not centred on the same surface point in two views.
  return std::max(1.0, features.keypoints[i].size / (2.0 * parameters_.sigma));
}

void SiftFeatureMatcher::extract(const RGBDFrame& frame, SiftFeatures& features) const {
  features = SiftFeatures{};
  features.focal_px = frame.intrinsics.fx;
  if (!frame.hasColor()) return;
  frame.validate("SIFT feature extraction");

  cv::Mat valid = (frame.depth == frame.depth) & (frame.depth > 0.0f);  // NaN != NaN
  if (frame.hasMask()) valid &= frame.mask > 0;
  if (parameters_.mask_erosion_px > 0) {
    const int k = 2 * parameters_.mask_erosion_px + 1;
    cv::erode(valid, valid, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  cv::Rect roi = cv::boundingRect(valid);
  if (roi.area() == 0) return;
  const int m = parameters_.roi_margin_px;
  roi = cv::Rect(roi.x - m, roi.y - m, roi.width + 2 * m, roi.height + 2 * m) &
        cv::Rect(0, 0, frame.width(), frame.height());

  cv::Mat gray;
  cv::cvtColor(frame.rgb(roi), gray, cv::COLOR_RGB2GRAY);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  // A small object image (Kinect v2's 512x424 puts a mug at 0.8 m on ~40x50 pixels) is enlarged
  // before detection so that SIFT's scale space has octaves to spare on it; keypoints are mapped back.
  const cv::Rect object = cv::boundingRect(valid);
  const double upscale =
      parameters_.min_object_size_px > 0
          ? std::clamp(parameters_.min_object_size_px / std::max(1.0, std::sqrt(static_cast<double>(object.area()))),
                       1.0, parameters_.max_upscale)
          : 1.0;
  cv::Mat detection_mask = valid(roi);
  if (upscale > 1.0) {
    cv::resize(gray, gray, cv::Size(), upscale, upscale, cv::INTER_CUBIC);
    cv::resize(detection_mask, detection_mask, gray.size(), 0, 0, cv::INTER_NEAREST);
  }
  sift_->detectAndCompute(gray, detection_mask, keypoints, descriptors);
  // OpenCV's SIFT (4.6; opencv/opencv#23123, open) builds its first octave on the image doubled with
  // INTER_LINEAR, whose pixel x' samples the input at x'/2 - 0.25 (pixel-centre convention), and then
  // reports x'/2: every keypoint is +0.25 px off in x and y. A constant image offset cancels in 2D
  // matching but not here, where keypoints are back-projected at their depth: at 0.7 m it moves each
  // 3D point ~0.3 mm sideways, differently in views that see the surface at different slants, and biased
  // every turntable pair (measured: ideal 45-view bunny, mean pair bias in y -0.011 -> +0.003 mm, error
  // at the half-turn 0.96 -> 0.77 mm). Corrected in the detection image's pixels, before the mapping back.
  for (cv::KeyPoint& kp : keypoints) kp.pt -= cv::Point2f(kSiftDoubledOctaveOffsetPx, kSiftDoubledOctaveOffsetPx);
  if (upscale > 1.0) {
    for (cv::KeyPoint& kp : keypoints) {
      // Pixel-centre convention of CameraIntrinsics::scaled: u = (u' + 0.5) / s - 0.5.
      kp.pt.x = static_cast<float>((kp.pt.x + 0.5) / upscale - 0.5);
      kp.pt.y = static_cast<float>((kp.pt.y + 0.5) / upscale - 0.5);
      kp.size = static_cast<float>(kp.size / upscale);
    }
  }

  const CameraIntrinsics& k = frame.intrinsics;
  // Each pixel's distance (pixels) to the nearest pixel off the object, for min_outline_distance_sizes, on the
  // object's bounding box grown by one pixel only: that ring is off the object, so every nearest pixel off it
  // lies inside (the same distances as over the whole frame, at the cost of the object's area).
  cv::Mat outline_distance;
  cv::Rect outline_box;
  const double outline_sizes = parameters_.min_outline_distance_sizes;
  if (outline_sizes > 0) {
    const cv::Mat object =
        frame.hasMask() ? cv::Mat(frame.mask > 0) : cv::Mat((frame.depth == frame.depth) & (frame.depth > 0.0f));
    outline_box = cv::boundingRect(object);
    outline_box = cv::Rect(outline_box.x - 1, outline_box.y - 1, outline_box.width + 2, outline_box.height + 2) &
                  cv::Rect(0, 0, frame.width(), frame.height());
    cv::distanceTransform(object(outline_box), outline_distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  }
  for (size_t i = 0; i < keypoints.size(); ++i) {
    cv::KeyPoint kp = keypoints[i];
    kp.pt.x += static_cast<float>(roi.x);
    kp.pt.y += static_cast<float>(roi.y);
    if (outline_sizes > 0) {
      const int u = static_cast<int>(std::lround(kp.pt.x)) - outline_box.x,
                v = static_cast<int>(std::lround(kp.pt.y)) - outline_box.y;
      if (u < 0 || v < 0 || u >= outline_box.width || v >= outline_box.height ||
          outline_distance.at<float>(v, u) < outline_sizes * kp.size)
        continue;  // off the object's box: outside the object, at distance 0
    }
    double depth = 0.0, incidence = 1.0;
    if (!keypointDepth(frame, kp.pt.x, kp.pt.y, parameters_.max_depth_residual, depth, &incidence)) continue;
    features.keypoints.push_back(kp);
    features.descriptors.push_back(descriptors.row(static_cast<int>(i)));
    features.points.push_back(k.backProject(kp.pt.x, kp.pt.y, static_cast<float>(depth)));
    features.incidence.push_back(static_cast<float>(incidence));
  }
}

bool keypointDepth(const RGBDFrame& frame, float x, float y, float max_residual, double& depth, double* incidence) {
  const int u = static_cast<int>(std::lround(x)), v = static_cast<int>(std::lround(y));
  constexpr int r = 2;
  if (u < r || v < r || u >= frame.width() - r || v >= frame.height() - r) return false;
  // Depth at the keypoint from a least-squares plane z = a + b du + c dv over the 5x5 window: one
  // pixel's depth carries the full sensor noise (and quantisation), the plane averages 25.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double zz = 0.0;
  for (int dv = -r; dv <= r; ++dv) {
    for (int du = -r; du <= r; ++du) {
      const float z = frame.depth.at<float>(v + dv, u + du);
      if (!(std::isfinite(z) && z > 0.0f) || (frame.hasMask() && frame.mask.at<uint8_t>(v + dv, u + du) == 0))
        return false;
      const Eigen::Vector3d p(1.0, u + du - x, v + dv - y);
      A += p * p.transpose();
      rhs += p * z;
      zz += static_cast<double>(z) * z;
    }
  }
  const Eigen::Vector3d plane = A.ldlt().solve(rhs);
  // RMS residual of the plane: a depth edge (two surfaces in the window) leaves centimetres, a slanted
  // face seen at a grazing angle (centimetres of depth across the window) only the sensor noise.
  const double sse = std::max(0.0, zz - plane.dot(rhs));
  if (std::sqrt(sse / ((2 * r + 1) * (2 * r + 1))) > max_residual) return false;
  depth = plane(0);
  if (incidence) {
    // Surface P(u, v) = z(u, v) r(u, v), r = ((u - cx) / fx, (v - cy) / fy, 1); its tangents at the
    // keypoint are z_u r + z (1/fx, 0, 0) and z_v r + z (0, 1/fy, 0) with z_u, z_v the plane's slopes.
    const CameraIntrinsics& k = frame.intrinsics;
    const Eigen::Vector3d ray((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
    const Eigen::Vector3d tu = plane(1) * ray + Eigen::Vector3d(depth / k.fx, 0.0, 0.0);
    const Eigen::Vector3d tv = plane(2) * ray + Eigen::Vector3d(0.0, depth / k.fy, 0.0);
    const Eigen::Vector3d normal = tu.cross(tv);
    const double norms = normal.norm() * ray.norm();
    *incidence = norms > 0 ? std::abs(normal.dot(ray)) / norms : 1.0;
  }
  return true;
}

void SiftFeatureMatcher::extractWarped(const RGBDFrame& warped, const cv::Mat& reference_pixel,
                                       const RGBDFrame& reference, SiftFeatures& features) const {
  SiftFeatures found;
  extract(warped, found);
  features = SiftFeatures{};
  features.focal_px = reference.intrinsics.fx;
  for (size_t i = 0; i < found.size(); ++i) {
    const cv::KeyPoint& kp = found.keypoints[i];
    // u' of the keypoint: the warp's map interpolated bilinearly (all four neighbours valid).
    const int u0 = static_cast<int>(std::floor(kp.pt.x)), v0 = static_cast<int>(std::floor(kp.pt.y));
    if (u0 < 0 || v0 < 0 || u0 + 1 >= reference_pixel.cols || v0 + 1 >= reference_pixel.rows) continue;
    const float a = kp.pt.x - u0, b = kp.pt.y - v0;
    const cv::Vec2f p00 = reference_pixel.at<cv::Vec2f>(v0, u0), p10 = reference_pixel.at<cv::Vec2f>(v0, u0 + 1),
                    p01 = reference_pixel.at<cv::Vec2f>(v0 + 1, u0),
                    p11 = reference_pixel.at<cv::Vec2f>(v0 + 1, u0 + 1);
    if (p00[0] < 0 || p10[0] < 0 || p01[0] < 0 || p11[0] < 0) continue;
    const cv::Vec2f p = (1 - a) * (1 - b) * p00 + a * (1 - b) * p10 + (1 - a) * b * p01 + a * b * p11;
    double depth = 0.0, incidence = 1.0;
    if (!keypointDepth(reference, p[0], p[1], parameters_.max_depth_residual, depth, &incidence)) continue;
    cv::KeyPoint at_reference = kp;
    at_reference.pt = cv::Point2f(p[0], p[1]);
    features.keypoints.push_back(at_reference);
    features.descriptors.push_back(found.descriptors.row(static_cast<int>(i)));
    features.points.push_back(reference.intrinsics.backProject(p[0], p[1], static_cast<float>(depth)));
    features.incidence.push_back(static_cast<float>(incidence));
  }
}

void SiftFeatureMatcher::match(const SiftFeatures& source, const SiftFeatures& target, FeatureMatches& matches) const {
  matches.clear();
  if (source.size() < 2 || target.size() < 2) return;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward;
  matcher.knnMatch(source.descriptors, target.descriptors, forward, 2);
  std::vector<int> backward_best;
  if (parameters_.mutual) {
    std::vector<cv::DMatch> backward;
    matcher.match(target.descriptors, source.descriptors, backward);
    backward_best.assign(target.size(), -1);
    for (const auto& b : backward) backward_best[b.queryIdx] = b.trainIdx;
  }
  for (const auto& pair : forward) {
    if (pair.size() < 2) continue;
    if (pair[0].distance >= parameters_.ratio * pair[1].distance) continue;  // Lowe's ratio test
    const int s = pair[0].queryIdx, t = pair[0].trainIdx;
    if (parameters_.mutual && backward_best[t] != s) continue;
    matches.source.push_back(source.points[s]);
    matches.target.push_back(target.points[t]);
    matches.sigma.push_back(parameters_.noise.pairSigma(
        source.points[s].z(), target.points[t].z(), 0.5 * (source.focal_px + target.focal_px), incidenceOf(source, s),
        incidenceOf(target, t), localisationScale(source, s), localisationScale(target, t)));
    matches.source_keypoint.push_back(s);
    matches.target_keypoint.push_back(t);
  }
}

void SiftFeatureMatcher::matchGuided(const SiftFeatures& source, const SiftFeatures& target,
                                     const Eigen::Matrix4d& source_to_target, FeatureMatches& matches) const {
  matches.clear();
  if (source.size() == 0 || target.size() == 0) return;
  const Eigen::Matrix3f R = source_to_target.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = source_to_target.topRightCorner<3, 1>().cast<float>();
  const float radius2 = static_cast<float>(parameters_.guided_radius * parameters_.guided_radius);
  // Candidate pairs (a few per keypoint) with their descriptor distances.
  struct Candidate {
    int s, t;
    float distance;
  };
  std::vector<Candidate> candidates;
  for (size_t s = 0; s < source.size(); ++s) {
    const Eigen::Vector3f predicted = R * source.points[s] + t;
    for (size_t j = 0; j < target.size(); ++j) {
      if ((target.points[j] - predicted).squaredNorm() > radius2) continue;
      const float d = static_cast<float>(cv::norm(source.descriptors.row(static_cast<int>(s)),
                                                  target.descriptors.row(static_cast<int>(j)), cv::NORM_L2));
      candidates.push_back({static_cast<int>(s), static_cast<int>(j), d});
    }
  }
  constexpr float kNone = std::numeric_limits<float>::max();
  std::vector<int> best_t(source.size(), -1), best_s(target.size(), -1);
  std::vector<float> d1(source.size(), kNone), d2(source.size(), kNone), back(target.size(), kNone);
  for (const Candidate& c : candidates) {
    if (c.distance < d1[c.s]) {
      d2[c.s] = d1[c.s];
      d1[c.s] = c.distance;
      best_t[c.s] = c.t;
    } else if (c.distance < d2[c.s]) {
      d2[c.s] = c.distance;
    }
    if (c.distance < back[c.t]) {
      back[c.t] = c.distance;
      best_s[c.t] = c.s;
    }
  }
  for (size_t s = 0; s < source.size(); ++s) {
    const int j = best_t[s];
    if (j < 0) continue;
    const bool distinct =
        d2[s] == kNone ? d1[s] < parameters_.guided_max_descriptor_distance : d1[s] < parameters_.guided_ratio * d2[s];
    if (!distinct || best_s[j] != static_cast<int>(s)) continue;
    matches.source.push_back(source.points[s]);
    matches.target.push_back(target.points[j]);
    matches.sigma.push_back(parameters_.noise.pairSigma(
        source.points[s].z(), target.points[j].z(), 0.5 * (source.focal_px + target.focal_px), incidenceOf(source, s),
        incidenceOf(target, j), localisationScale(source, s), localisationScale(target, j)));
    matches.source_keypoint.push_back(static_cast<int>(s));
    matches.target_keypoint.push_back(j);
  }
}

}  // namespace kinect3d
