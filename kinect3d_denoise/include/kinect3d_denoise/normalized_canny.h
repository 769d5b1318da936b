#pragma once
// Canny with MATLAB's convention for thresholds (the one the thesis' 0.01 / 0.1 refer to): the
// gradient magnitude is normalised by its maximum over the image, so the hysteresis thresholds are
// fractions of the strongest edge. A per-pixel gain on the gradient lowers the thresholds locally,
// which is how the adaptive in-hole threshold of 4.2.1 is applied without re-running Canny per region.
#include <opencv2/core.hpp>

namespace kinect3d {

struct NormalizedCannyParams {
  double gaussian_sigma = 0.1;  ///< Smoothing before differentiation (pixels); 0.1 is nearly none.
  double low_threshold = 0.01;  ///< Hysteresis low threshold, fraction of the maximum gradient.
  double high_threshold = 0.1;  ///< Hysteresis high threshold, fraction of the maximum gradient.
};

/// Intermediate images of normalizedCanny(), kept by a caller that runs it on a stream of frames
/// of one size so they are allocated once.
struct NormalizedCannyBuffers {
  cv::Mat smoothed, dx, dy, dx16, dy16;
};

/// Edges (CV_8UC1, 255 = edge) of a CV_32F or CV_8U image of 1 or 3 channels. With several channels the strongest
/// channel's gradient is used at each pixel (OpenCV's colour Canny). `gain`, when not empty, is a
/// CV_32FC1 map >= 1 multiplying the gradient before thresholding (the normalisation still uses the
/// ungained maximum), i.e. dividing both thresholds by the gain at that pixel.
void normalizedCanny(const cv::Mat& image, const NormalizedCannyParams& params, cv::Mat& edges,
                     const cv::Mat& gain = cv::Mat(), NormalizedCannyBuffers* buffers = nullptr);

}  // namespace kinect3d
