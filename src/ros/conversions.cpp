#include "ros/conversions.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>
#include <boost/make_shared.hpp>

#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"

namespace enc = sensor_msgs::image_encodings;

namespace kinect3d::ros_conversions {

namespace {

// cv_bridge wraps the message's buffer as step x height bytes without checking its length, so a
// truncated or corrupt message (a damaged bag) would be read past its end: check before converting.
void checkImageBuffer(const sensor_msgs::Image& image, const std::string& what) {
  if (image.width == 0 || image.height == 0) throw InputError(what + ": image is empty (0x0)");
  int bytes_per_pixel = 0;
  try {
    bytes_per_pixel = enc::numChannels(image.encoding) * enc::bitDepth(image.encoding) / 8;
  } catch (const std::exception&) {
    throw InputError(what + ": unknown image encoding '" + image.encoding + "'");
  }
  const size_t row_bytes = static_cast<size_t>(image.width) * bytes_per_pixel;
  const size_t needed = static_cast<size_t>(image.step) * image.height;
  if (image.step < row_bytes || image.data.size() < needed) {
    throw InputError(what + ": " + std::to_string(image.width) + "x" + std::to_string(image.height) + " " +
                     image.encoding + " with step " + std::to_string(image.step) + " needs " + std::to_string(needed) +
                     " bytes but the message has " + std::to_string(image.data.size()) + " (truncated or corrupt)");
  }
}

}  // namespace

CameraIntrinsics fromCameraInfo(const sensor_msgs::CameraInfo& info) {
  CameraIntrinsics k;
  k.width = static_cast<int>(info.width);
  k.height = static_cast<int>(info.height);
  k.fx = info.K[0];
  k.cx = info.K[2];
  k.fy = info.K[4];
  k.cy = info.K[5];
  k.distortion_model = info.distortion_model;
  k.distortion = info.D;
  return k;
}

sensor_msgs::CameraInfo toCameraInfo(const CameraIntrinsics& k, const std_msgs::Header& header) {
  sensor_msgs::CameraInfo info;
  info.header = header;
  info.width = k.width;
  info.height = k.height;
  info.distortion_model = k.distortion_model.empty() ? "plumb_bob" : k.distortion_model;
  info.D = k.distortion.empty() ? std::vector<double>(5, 0.0) : k.distortion;
  info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  return info;
}

cv::Mat colorFromImage(const sensor_msgs::Image& image, const std::string& what) {
  const std::string& e = image.encoding;
  if (e != enc::RGB8 && e != enc::BGR8 && e != enc::RGBA8 && e != enc::BGRA8 && e != enc::MONO8) {
    throw InputError(what + ": unsupported colour encoding '" + e + "' (expected rgb8, bgr8, rgba8, bgra8 or mono8)");
  }
  checkImageBuffer(image, what);
  try {
    return cv_bridge::toCvCopy(image, enc::RGB8)->image;
  } catch (const cv_bridge::Exception& ex) {
    throw InputError(what + ": cannot convert colour image (" + ex.what() + ")");
  }
}

cv::Mat depthFromImage(const sensor_msgs::Image& image, const std::string& what) {
  if (image.encoding != enc::TYPE_16UC1 && image.encoding != enc::TYPE_32FC1 && image.encoding != enc::MONO16) {
    throw InputError(what + ": unsupported depth encoding '" + image.encoding +
                     "' (REP 118: 16UC1 millimetres or 32FC1 metres)");
  }
  checkImageBuffer(image, what);
  cv_bridge::CvImageConstPtr cv;
  try {
    cv = cv_bridge::toCvShare(image, nullptr);
  } catch (const cv_bridge::Exception& ex) {
    throw InputError(what + ": cannot convert depth image (" + ex.what() + ")");
  }
  return cv->image.depth() == CV_16U ? depthFromUint16(cv->image, 1000.0) : depthFromFloatMetres(cv->image);
}

RGBDFrame frameFromImages(const sensor_msgs::Image& rgb, const sensor_msgs::Image& depth,
                          const sensor_msgs::CameraInfo& info) {
  RGBDFrame f;
  if (info.K[0] <= 0.0 || info.K[4] <= 0.0) {
    throw InputError("camera_info for '" + depth.header.frame_id + "' is missing or uncalibrated (K is zero)");
  }
  f.rgb = colorFromImage(rgb, "rgb image");
  f.depth = depthFromImage(depth, "depth image");
  f.intrinsics = fromCameraInfo(info);
  if (f.intrinsics.width == 0) f.intrinsics.width = f.depth.cols, f.intrinsics.height = f.depth.rows;
  f.stamp = depth.header.stamp.toSec();
  f.validate("frame at " + std::to_string(f.stamp));
  return f;
}

RGBDFrame frameFromView(const kinect3d::RGBDView& view) {
  const std::string what = "RGBDView " + std::to_string(view.view_id);
  RGBDFrame f;
  f.view_id = view.view_id;
  f.stamp = view.header.stamp.toSec();
  f.steps = view.steps;
  f.intrinsics = fromCameraInfo(view.camera_info);
  if (view.camera_info.K[0] <= 0.0) throw InputError(what + ": camera_info missing (K is zero)");
  if (view.rgb.width > 0) f.rgb = colorFromImage(view.rgb, what + " rgb");
  f.depth = depthFromImage(view.depth, what + " depth");
  if (view.mask.width > 0) {
    if (view.mask.encoding != enc::MONO8 && view.mask.encoding != enc::TYPE_8UC1) {
      throw InputError(what + ": mask encoding '" + view.mask.encoding + "' is not mono8");
    }
    checkImageBuffer(view.mask, what + " mask");
    f.mask = cv_bridge::toCvCopy(view.mask)->image > 0;
  }
  f.validate(what);
  // A view is what the user chose to keep: one without a single depth reading (lens covered, object
  // out of range, a driver fault) cannot be processed by any stage, so it is named here, once.
  if (holeFraction(f.depth) >= 1.0) throw InputError(what + ": no valid depth (every pixel is 0 or NaN)");
  return f;
}

sensor_msgs::ImagePtr imageFromColor(const cv::Mat& rgb, const std_msgs::Header& header) {
  return cv_bridge::CvImage(header, enc::RGB8, rgb).toImageMsg();
}

sensor_msgs::ImagePtr imageFromDepth(const cv::Mat& depth_m, const std_msgs::Header& header,
                                     const std::string& encoding) {
  if (encoding == enc::TYPE_16UC1)
    return cv_bridge::CvImage(header, enc::TYPE_16UC1, depthToUint16(depth_m)).toImageMsg();
  return cv_bridge::CvImage(header, enc::TYPE_32FC1, depth_m).toImageMsg();
}

sensor_msgs::ImagePtr imageFromMono(const cv::Mat& mono8, const std_msgs::Header& header) {
  return cv_bridge::CvImage(header, enc::MONO8, mono8).toImageMsg();
}

kinect3d::RGBDView::Ptr viewFromFrame(const RGBDFrame& frame, const std_msgs::Header& header,
                                      const std::string& depth_encoding) {
  auto view = boost::make_shared<kinect3d::RGBDView>();
  view->header = header;
  view->view_id = frame.view_id;
  view->camera_info = toCameraInfo(frame.intrinsics, header);
  if (frame.hasColor()) view->rgb = *imageFromColor(frame.rgb, header);
  view->depth = *imageFromDepth(frame.depth, header, depth_encoding);
  if (frame.hasMask()) view->mask = *imageFromMono(frame.mask, header);
  view->steps = frame.steps;
  return view;
}

}  // namespace kinect3d::ros_conversions
