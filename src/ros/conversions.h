#pragma once
// Conversions between ROS messages and the stage types: the only place the ROS layer touches
// image encodings (through cv_bridge) and camera_info.
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "kinect3d/RGBDView.h"
#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d::ros_conversions {

CameraIntrinsics fromCameraInfo(const sensor_msgs::CameraInfo& info);
sensor_msgs::CameraInfo toCameraInfo(const CameraIntrinsics& k, const std_msgs::Header& header);

/// rgb8 / bgr8 / rgba8 / bgra8 / mono8 -> CV_8UC3 RGB. Throws InputError naming `what` and the encoding.
cv::Mat colorFromImage(const sensor_msgs::Image& image, const std::string& what);
/// 16UC1 (mm) or 32FC1 (m) -> CV_32FC1 metres with NaN invalid. Throws InputError naming `what`.
cv::Mat depthFromImage(const sensor_msgs::Image& image, const std::string& what);

/// Builds a frame from driver topics; throws InputError on encodings, mismatched sizes, missing
/// camera_info (all-zero K).
RGBDFrame frameFromImages(const sensor_msgs::Image& rgb, const sensor_msgs::Image& depth,
                          const sensor_msgs::CameraInfo& info);

RGBDFrame frameFromView(const kinect3d::RGBDView& view);
/// Depth is published as 32FC1 metres (REP 118) unless depth_encoding is "16UC1".
kinect3d::RGBDView::Ptr viewFromFrame(const RGBDFrame& frame, const std_msgs::Header& header,
                                      const std::string& depth_encoding = "32FC1");

sensor_msgs::ImagePtr imageFromColor(const cv::Mat& rgb, const std_msgs::Header& header);
sensor_msgs::ImagePtr imageFromDepth(const cv::Mat& depth_m, const std_msgs::Header& header,
                                     const std::string& encoding = "32FC1");
sensor_msgs::ImagePtr imageFromMono(const cv::Mat& mono8, const std_msgs::Header& header);

}  // namespace kinect3d::ros_conversions
