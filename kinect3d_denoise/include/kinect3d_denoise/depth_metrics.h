#pragma once
// Error measures of the hole-filling benchmark (thesis 4.3): MAE over the synthetic holes
// (Eq. 4.12), MAE over the synthetic holes inside object-boundary hole regions J' (Eq. 4.13), and
// SSIM (Wang et al. 2004, the thesis' [33]).
#include <opencv2/core.hpp>

namespace kinect3d {

/// Eq. 4.12 (Eq. 4.13 with `region` = J'): mean |recovered - truth| over the pixels where
/// `degraded` is a hole (NaN or <= 0), `truth` is valid and `region` (CV_8UC1, optional) is set.
/// A pixel the method left unfilled counts as recovered = 0, as it would in the 8-bit files.
/// All depth images CV_32FC1 of one size. Returns NaN when no pixel qualifies.
double holeMeanAbsoluteError(const cv::Mat& recovered, const cv::Mat& truth, const cv::Mat& degraded,
                             const cv::Mat& region = cv::Mat(), int* pixels = nullptr);

/// Mean SSIM of two CV_32FC1 depth images (holes as 0) with an 11x11 Gaussian window (sigma 1.5),
/// K1 = 0.01, K2 = 0.03 and the given dynamic range (255 for 8-bit grey levels).
double structuralSimilarity(const cv::Mat& a, const cv::Mat& b, double dynamic_range);

}  // namespace kinect3d
