#include "kinect3d_registration/predicted_view_warp.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void PredictedViewWarp::compute(const RGBDFrame& current, const RGBDFrame& reference,
                                const Eigen::Matrix4d& current_to_reference, RGBDFrame& warped,
                                cv::Mat& reference_pixel) const {
  current.validate("predicted view warp (current view)");
  reference.validate("predicted view warp (reference view)");
  if (!reference.hasColor()) throw InputError("predicted view warp: the reference view has no colour");
  const int w = current.width(), h = current.height();
  warped = RGBDFrame{};
  warped.intrinsics = current.intrinsics;
  warped.view_id = current.view_id;
  warped.stamp = current.stamp;
  warped.depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  warped.mask = cv::Mat::zeros(h, w, CV_8UC1);
  reference_pixel = cv::Mat(h, w, CV_32FC2, cv::Scalar(-1.0f, -1.0f));
  cv::Mat map_x(h, w, CV_32FC1, cv::Scalar(-1.0f)), map_y(h, w, CV_32FC1, cv::Scalar(-1.0f));

  const Eigen::Matrix3f R = current_to_reference.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = current_to_reference.topRightCorner<3, 1>().cast<float>();
  const CameraIntrinsics& kc = current.intrinsics;
  const CameraIntrinsics& kr = reference.intrinsics;
  const int rw = reference.width(), rh = reference.height();
  for (int v = 0; v < h; ++v) {
    const float* z_row = current.depth.ptr<float>(v);
    const uint8_t* m_row = current.hasMask() ? current.mask.ptr<uint8_t>(v) : nullptr;
    for (int u = 0; u < w; ++u) {
      const float z = z_row[u];
      if (!(z > 0.0f) || (m_row && m_row[u] == 0)) continue;  // NaN fails z > 0
      const Eigen::Vector3f Y = R * kc.backProject(static_cast<float>(u), static_cast<float>(v), z) + t;  // Eq. W1
      if (!(Y.z() > 0.0f)) continue;
      const Eigen::Vector2f p = kr.project(Y);
      const int ru = static_cast<int>(std::lround(p.x())), rv = static_cast<int>(std::lround(p.y()));
      if (ru < 0 || rv < 0 || ru >= rw || rv >= rh) continue;
      if (reference.hasMask() && reference.mask.at<uint8_t>(rv, ru) == 0) continue;
      const float zr = reference.depth.at<float>(rv, ru);
      if (!(std::abs(zr - Y.z()) < parameters_.max_depth_difference)) continue;  // occluded or not seen
      map_x.at<float>(v, u) = p.x();
      map_y.at<float>(v, u) = p.y();
      reference_pixel.at<cv::Vec2f>(v, u) = cv::Vec2f(p.x(), p.y());
      warped.depth.at<float>(v, u) = z;
      warped.mask.at<uint8_t>(v, u) = 255;
    }
  }
  cv::remap(reference.rgb, warped.rgb, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  warped.steps = current.steps;
  warped.steps.push_back("predicted_view_warp");
}

}  // namespace kinect3d
