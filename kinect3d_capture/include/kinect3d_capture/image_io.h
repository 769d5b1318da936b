#pragma once
// Image files with errors that name the file: the single place that reads and writes PNGs, so
// channel order (files are BGR for OpenCV, frames are RGB) and bit-depth checks live in one spot.
#include <string>

#include <opencv2/core.hpp>

namespace kinect3d {

/// Colour image as CV_8UC3 RGB. Throws InputError when unreadable or not 8-bit colour/grey.
cv::Mat readColorImage(const std::string& path);
/// Writes a CV_8UC3 RGB image.
void writeColorImage(const std::string& path, const cv::Mat& rgb);
/// Single-channel image of any depth as stored (CV_8U, CV_16U or CV_32F). Throws InputError
/// when unreadable or multi-channel.
cv::Mat readSingleChannelImage(const std::string& path);
/// 16-bit single-channel PNG (depth in mm or TUM units). Throws InputError when not 16-bit.
cv::Mat readDepth16(const std::string& path);
/// Writes any single-channel image (8- or 16-bit PNG; 32F as TIFF by extension).
void writeImage(const std::string& path, const cv::Mat& image);

}  // namespace kinect3d
