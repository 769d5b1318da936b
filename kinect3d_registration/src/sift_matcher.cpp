#include "kinect3d_registration/sift_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include <opencv2/imgproc.hpp>

namespace kinect3d {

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
  sift_->detectAndCompute(gray, valid(roi), keypoints, descriptors);

  const CameraIntrinsics& k = frame.intrinsics;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    cv::KeyPoint kp = keypoints[i];
    kp.pt.x += static_cast<float>(roi.x);
    kp.pt.y += static_cast<float>(roi.y);
    const int u = static_cast<int>(std::lround(kp.pt.x)), v = static_cast<int>(std::lround(kp.pt.y));
    constexpr int r = 2;
    if (u < r || v < r || u >= frame.width() - r || v >= frame.height() - r) continue;
    // Depth at the keypoint from a least-squares plane z = a + b du + c dv over the 5x5 window: one
    // pixel's depth carries the full sensor noise (and quantisation), the plane averages 25.
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    float lo = std::numeric_limits<float>::max(), hi = 0.0f;
    bool complete = true;
    for (int dv = -r; dv <= r && complete; ++dv) {
      for (int du = -r; du <= r; ++du) {
        const float z = frame.depth.at<float>(v + dv, u + du);
        if (!(std::isfinite(z) && z > 0.0f) || (frame.hasMask() && frame.mask.at<uint8_t>(v + dv, u + du) == 0)) {
          complete = false;
          break;
        }
        lo = std::min(lo, z);
        hi = std::max(hi, z);
        const Eigen::Vector3d x(1.0, u + du - kp.pt.x, v + dv - kp.pt.y);
        A += x * x.transpose();
        rhs += x * z;
      }
    }
    if (!complete || hi - lo > parameters_.max_depth_spread) continue;
    const double depth = A.ldlt().solve(rhs)(0);
    features.keypoints.push_back(kp);
    features.descriptors.push_back(descriptors.row(static_cast<int>(i)));
    features.points.push_back(k.backProject(kp.pt.x, kp.pt.y, static_cast<float>(depth)));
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
    matches.sigma.push_back(parameters_.noise.pairSigma(source.points[s].z(), target.points[t].z(),
                                                        0.5 * (source.focal_px + target.focal_px)));
    matches.source_keypoint.push_back(s);
    matches.target_keypoint.push_back(t);
  }
}

}  // namespace kinect3d
