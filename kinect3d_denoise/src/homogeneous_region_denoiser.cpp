#include "kinect3d_denoise/homogeneous_region_denoiser.h"

#include <cmath>
#include <limits>
#include <memory>

#include "kinect3d_capture/error.h"

namespace kinect3d {

struct HomogeneousRegionDenoiser::Buffers {
  cv::Mat source;
  std::unique_ptr<TrilateralKernel> kernel;
};

void HomogeneousRegionDenoiser::compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& edges,
                                        cv::Mat& denoised) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("denoising: depth must be CV_32FC1");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size()))
    throw InputError("denoising: colour image must be CV_8UC3 of the depth image's size");
  if (!edges.empty() && (edges.type() != CV_8UC1 || edges.size() != depth_m.size()))
    throw InputError("denoising: edge image must be CV_8UC1 of the depth image's size");
  if (params_.window < 1 || params_.window % 2 == 0) throw InputError("denoising: window must be odd");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Buffers& b = buffers_.get();
  cv::Mat& source = b.source;  // the input with holes as NaN (denoised may be depth_m itself)
  source.create(depth_m.size(), CV_32FC1);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* out = source.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) out[u] = (std::isfinite(in[u]) && in[u] > 0.f) ? in[u] : nan;
  }
  source.copyTo(denoised);  // OpenCV's output convention: denoised's buffer is reused when it fits
  const int r = params_.window / 2;
  if (r == 0) return;
  if (!b.kernel || !b.kernel->builtFor(params_.kernel, r))
    b.kernel = std::make_unique<TrilateralKernel>(params_.kernel, r);
  TrilateralKernel& kernel = *b.kernel;
  kernel.setImages(rgb, edges);
  for (int v = 0; v < source.rows; ++v) {
    const float* in = source.ptr<float>(v);
    float* out = denoised.ptr<float>(v);
    if (r == 1) {
      kernel.weightedMeanRow3x3(source, v, out);  // the default window, inlined
      continue;
    }
    for (int u = 0; u < source.cols; ++u) {
      if (std::isnan(in[u])) continue;
      kernel.weightedMean(source, u, v, r, TrilateralTerms::kAll, &out[u]);  // Eq. 4.8, p itself has weight 1
    }
  }
}

}  // namespace kinect3d
