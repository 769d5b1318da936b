#include "kinect3d_capture/image_io.h"

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

std::string depthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit";
    case CV_16U: return "16-bit";
    case CV_32F: return "32-bit float";
    default: return "type " + std::to_string(depth);
  }
}

cv::Mat readOrThrow(const std::string& path, int flags) {
  if (!std::ifstream(path).good()) throw InputError(path + ": file not found");
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": unreadable image (" + e.what() + ")");
  }
  if (image.empty()) throw InputError(path + ": unreadable image (corrupt or unsupported format)");
  return image;
}

}  // namespace

cv::Mat readColorImage(const std::string& path) {
  cv::Mat image = readOrThrow(path, cv::IMREAD_UNCHANGED);
  if (image.depth() != CV_8U) throw InputError(path + ": colour image must be 8-bit, found " + depthName(image.depth()));
  cv::Mat rgb;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGB); break;
    default: throw InputError(path + ": colour image has " + std::to_string(image.channels()) + " channels");
  }
  return rgb;
}

void writeColorImage(const std::string& path, const cv::Mat& rgb) {
  CV_Assert(rgb.type() == CV_8UC3);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeImage(path, bgr);
}

cv::Mat readSingleChannelImage(const std::string& path) {
  cv::Mat image = readOrThrow(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (image.channels() != 1) {
    throw InputError(path + ": expected a single-channel image, found " + std::to_string(image.channels()) +
                     " channels");
  }
  return image;
}

cv::Mat readDepth16(const std::string& path) {
  cv::Mat image = readSingleChannelImage(path);
  if (image.depth() != CV_16U) throw InputError(path + ": depth must be 16-bit, found " + depthName(image.depth()));
  return image;
}

void writeImage(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot write image (" + e.what() + ")");
  }
  if (!ok) throw InputError(path + ": cannot write image");
}

}  // namespace kinect3d
