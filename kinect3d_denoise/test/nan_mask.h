#pragma once
// NaN masks for the tests: OpenCV's `m != m` is not reliably true for NaN (its SIMD path compares
// ordered), while `m == m` is false for NaN on every path.
#include <opencv2/core.hpp>

namespace kinect3d_test {

inline cv::Mat nanMask(const cv::Mat& m) { return ~(m == m); }
inline int nanCount(const cv::Mat& m) { return cv::countNonZero(nanMask(m)); }

}  // namespace kinect3d_test
