#include "kinect3d_modeling/view_samples.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void ViewSampler::compute(const RGBDFrame& frame, ViewSamples& samples) const {
  frame.validate("view samples");
  const ViewSamplingParameters& p = parameters_;
  samples = ViewSamples();
  samples.factor = superResolutionFactor(frame);
  const int k = samples.factor;
  samples.focal_native = frame.intrinsics.fx / k;
  const int rows = frame.height(), cols = frame.width();
  cv::Mat valid = frame.depth == frame.depth;
  if (frame.hasMask()) valid &= frame.mask > 0;
  cv::Mat depth(rows, cols, CV_32F, cv::Scalar(std::nanf("")));
  frame.depth.copyTo(depth, valid);

  // Depth edges over one sensor pixel (k pixels of a super-resolved grid), and the object's border: both
  // sides of a jump lose edge_margin sensor pixels, as does the silhouette (mixed / flying pixels lie
  // between the two depths there).
  cv::Mat edge = cv::Mat::zeros(rows, cols, CV_8U);
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const float limit = static_cast<float>(p.edge_jump * z + p.edge_sigmas * p.noise.axialSigma(z));
      const int du[4] = {k, -k, 0, 0}, dv[4] = {0, 0, k, -k};
      for (int n = 0; n < 4; ++n) {
        const int uu = u + du[n], vv = v + dv[n];
        if (uu < 0 || vv < 0 || uu >= cols || vv >= rows) continue;  // the image border is not an edge
        const float zn = depth.at<float>(vv, uu);
        if (!(zn > 0) || std::abs(zn - z) > limit) {
          edge.at<uint8_t>(v, u) = 255;
          break;
        }
      }
    }
  }
  cv::Mat removed = edge;
  if (p.edge_margin > 0) {
    // A pixel flagged above is the first of its side; dilate to edge_margin sensor pixels in all.
    const int r = (p.edge_margin - 1) * k + (k - 1);
    if (r > 0) cv::dilate(edge, removed, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
    for (int v = 0; v < rows; ++v) {
      for (int u = 0; u < cols; ++u) {
        if (removed.at<uint8_t>(v, u) && depth.at<float>(v, u) > 0) {
          depth.at<float>(v, u) = std::nanf("");
          ++samples.removed_edges;
        }
      }
    }
  }

  // Normals from a validity-normalised box average of the depth (window normal_window sensor pixels), by
  // the cross product of the back-projected neighbours one window apart.
  const int w = std::max(1, p.normal_window * k);
  cv::Mat has = depth == depth, filled, count, smooth;
  depth.copyTo(filled);
  filled.setTo(0, ~has);
  cv::boxFilter(filled, smooth, CV_32F, cv::Size(2 * w + 1, 2 * w + 1), cv::Point(-1, -1), false);
  cv::boxFilter(has / 255, count, CV_32F, cv::Size(2 * w + 1, 2 * w + 1), cv::Point(-1, -1), false);
  smooth /= count;
  const CameraIntrinsics& K = frame.intrinsics;
  samples.normals = cv::Mat(rows, cols, CV_32FC3, cv::Scalar::all(std::nanf("")));
  samples.weight = cv::Mat::zeros(rows, cols, CV_32F);
  const float inv_k2 = 1.f / static_cast<float>(k * k);
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const int u0 = std::max(0, u - w), u1 = std::min(cols - 1, u + w);
      const int v0 = std::max(0, v - w), v1 = std::min(rows - 1, v + w);
      const float zl = smooth.at<float>(v, u0), zr = smooth.at<float>(v, u1);
      const float zt = smooth.at<float>(v0, u), zb = smooth.at<float>(v1, u);
      if (!(zl > 0 && zr > 0 && zt > 0 && zb > 0) || u1 == u0 || v1 == v0) {
        depth.at<float>(v, u) = std::nanf("");
        continue;
      }
      const Eigen::Vector3f a = K.backProject(u1, v, zr) - K.backProject(u0, v, zl);
      const Eigen::Vector3f b = K.backProject(u, v1, zb) - K.backProject(u, v0, zt);
      Eigen::Vector3f n = a.cross(b);
      if (!(n.norm() > 0)) {
        depth.at<float>(v, u) = std::nanf("");
        continue;
      }
      n.normalize();
      const Eigen::Vector3f point = K.backProject(u, v, z);
      if (n.dot(point) > 0) n = -n;  // towards the camera
      const double incidence = std::abs(n.dot(point.normalized()));
      if (incidence < p.min_incidence) {
        depth.at<float>(v, u) = std::nanf("");
        continue;
      }
      const double sigma = p.noise.pointSigma(z, samples.focal_native, incidence);
      samples.normals.at<cv::Vec3f>(v, u) = cv::Vec3f(n.x(), n.y(), n.z());
      samples.weight.at<float>(v, u) = static_cast<float>(1.0 / (sigma * sigma)) * inv_k2;
    }
  }
  samples.depth = depth;
}

void ViewSampler::toCloud(const RGBDFrame& frame, const ViewSamples& samples, ViewCloud& cloud,
                          std::vector<float>& weights) {
  cloud.clear();
  weights.clear();
  const CameraIntrinsics& K = frame.intrinsics;
  for (int v = 0; v < samples.depth.rows; ++v) {
    for (int u = 0; u < samples.depth.cols; ++u) {
      const float z = samples.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      ViewPoint p;
      p.getVector3fMap() = K.backProject(u, v, z);
      const cv::Vec3f n = samples.normals.at<cv::Vec3f>(v, u);
      p.normal_x = n[0], p.normal_y = n[1], p.normal_z = n[2];
      if (frame.hasColor()) {
        const cv::Vec3b c = frame.rgb.at<cv::Vec3b>(v, u);
        p.r = c[0], p.g = c[1], p.b = c[2];
      } else {
        p.r = p.g = p.b = 200;
      }
      p.a = 255;
      p.curvature = 0;
      cloud.push_back(p);
      weights.push_back(samples.weight.at<float>(v, u));
    }
  }
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
}

}  // namespace kinect3d
