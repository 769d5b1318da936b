#pragma once
// The one place that knows depth encodings (REP 118 and dataset variants). Inside the stages
// depth is CV_32FC1 metres with NaN invalid; these functions convert at the edges.
#include <string>

#include <opencv2/core.hpp>

namespace kinect3d {

/// 16-bit depth in 1/units_per_metre metres (1000 for REP 118 mm, 5000 for TUM), 0 = invalid,
/// to float metres with NaN invalid.
cv::Mat depthFromUint16(const cv::Mat& depth_u16, double units_per_metre = 1000.0);

/// Float metres (32FC1, REP 118) with NaN, +-inf or <= 0 invalid, to float metres with NaN invalid.
cv::Mat depthFromFloatMetres(const cv::Mat& depth_f32);

/// Any supported encoding to float metres: CV_16UC1 (mm), CV_32FC1 (m), CV_8UC1 (grey levels
/// used as they are, 0 = hole; for the Middlebury benchmark only).
cv::Mat depthToMetres(const cv::Mat& depth, const std::string& what = "depth");

/// Float metres to 16-bit units (1000 = mm), rounded; NaN and values beyond 65535 units become 0.
cv::Mat depthToUint16(const cv::Mat& depth_m, double units_per_metre = 1000.0);

/// A depth file as stored (readSingleChannelImage) to float metres, for tools that write their result
/// back in the input's encoding: CV_16U in 1/units_per_metre metres, CV_32F metres, CV_8U grey levels
/// used as they are (Middlebury). Throws InputError naming `what` for other types.
cv::Mat depthFromStored(const cv::Mat& stored, double units_per_metre, const std::string& what = "depth");

/// The inverse: float metres to `stored_depth` (CV_8U: grey levels, saturated at 255; CV_16U: 1 /
/// units_per_metre metres; CV_32F: metres, NaN kept).
cv::Mat depthToStored(const cv::Mat& depth_m, int stored_depth, double units_per_metre);

}  // namespace kinect3d
