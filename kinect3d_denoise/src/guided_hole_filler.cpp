#include "kinect3d_denoise/guided_hole_filler.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "kinect3d_capture/error.h"
#include "kinect3d_denoise/bicubic_hole_filler.h"

namespace kinect3d {

void GuidedHoleFiller::compute(const cv::Mat& rgb, const cv::Mat& depth_m, cv::Mat& filled,
                               const cv::Mat& fill_region) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("guided hole filling: depth must be CV_32FC1");
  if (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size())
    throw InputError("guided hole filling: colour image must be CV_8UC3 of the depth image's size");
  cv::Mat initial;
  BicubicHoleFiller().compute(depth_m, initial, fill_region);
  cv::Mat known = initial == initial;  // not NaN
  cv::Mat source = initial.clone();
  source.setTo(0.f, ~known);
  cv::Mat guide, smoothed;
  rgb.convertTo(guide, CV_32FC3, 1.0 / 255.0);
  cv::ximgproc::guidedFilter(guide, source, smoothed, params_.radius, params_.eps);
  filled = initial.clone();
  cv::Mat holes = ~(depth_m == depth_m) | (depth_m <= 0.f);
  if (params_.smooth_valid)
    smoothed.copyTo(filled, known);
  else
    smoothed.copyTo(filled, known & holes);
}

}  // namespace kinect3d
