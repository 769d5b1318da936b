#include "kinect3d_denoise/depth_denoiser.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {

std::string toString(DenoiseMethod method) {
  switch (method) {
    case DenoiseMethod::kTrilateral:
      return "trilateral";
    case DenoiseMethod::kJointBilateral:
      return "jbf";
    case DenoiseMethod::kGuided:
      return "guided";
    case DenoiseMethod::kBicubic:
      return "bicubic";
    case DenoiseMethod::kMedian:
      return "median";
    case DenoiseMethod::kNone:
      return "none";
  }
  return "?";
}

std::vector<DenoiseMethod> allDenoiseMethods() {
  return {DenoiseMethod::kTrilateral, DenoiseMethod::kJointBilateral, DenoiseMethod::kGuided,
          DenoiseMethod::kBicubic,    DenoiseMethod::kMedian,         DenoiseMethod::kNone};
}

DenoiseMethod denoiseMethodFromString(const std::string& name) {
  for (DenoiseMethod m : allDenoiseMethods())
    if (toString(m) == name) return m;
  throw InputError("unknown denoise method '" + name + "' (expected trilateral, jbf, guided, bicubic, median or none)");
}

std::vector<DenoiseParamRef> denoiseParamTable(DepthDenoiserParams& p) {
  DepthEdgeParams& e = p.edges;
  return {
      {"mask_dilation", "holes are filled within the object mask dilated by this square (px)", &p.mask_dilation},
      {"fill_beyond_readings", "without a mask, also fill outside the bounding box of the valid readings",
       &p.fill_beyond_readings},
      {"canny_sigma", "Gaussian sigma before Canny, colour and depth (4.2.1, 4.2.2)", &e.color.canny.gaussian_sigma},
      {"canny_low", "Canny low threshold, fraction of the maximum gradient", &e.color.canny.low_threshold},
      {"canny_high", "Canny high threshold, fraction of the maximum gradient", &e.color.canny.high_threshold},
      {"adaptive_in_holes", "lower the colour Canny thresholds inside holes by their colour variance",
       &e.color.adaptive_in_holes},
      {"hole_variance_scale", "in-hole threshold scale = this * var(hole colours) / var(image colours)",
       &e.color.variance_scale},
      {"hole_min_threshold_scale", "lower bound of the in-hole threshold scale", &e.color.min_threshold_scale},
      {"depth_median_size", "median filter before depth Canny (4.2.2): 1, 3 or 5", &e.noisy_depth.median_size},
      {"hole_window", "m of Eq. 4.1", &e.hole_window},
      {"hole_sigma", "sigma_m of Eq. 4.1", &e.hole_sigma},
      {"hole_threshold", "th of Eq. 4.1", &e.hole_weight_threshold},
      {"plane_window", "initial h of Eq. 4.3", &e.plane_window},
      {"plane_max_window", "largest h of Eq. 4.3", &e.plane_max_window},
      {"plane_min_valid_fraction", "h grows until this fraction is non-hole", &e.plane_min_valid_fraction},
      {"plane_variance_threshold", "t of Eq. 4.5 (quantisation steps squared)", &e.plane_variance_threshold},
      {"quantisation_step_per_m2", "Kinect depth step = this * z^2 (m), the unit of t for metric depth",
       &e.quantisation_step_per_m2},
      {"spatial_sigma", "sigma_d of Eq. 4.8 (px)", &p.fill.kernel.spatial_sigma},
      {"color_epsilon", "epsilon of Eq. 4.10 (RGB in [0,1])", &p.fill.kernel.color_epsilon},
      {"fill_window", "initial n of Algorithm 4.1", &p.fill.initial_window},
      {"fill_max_window", "largest n of Algorithm 4.1", &p.fill.max_window},
      {"fill_min_known_fraction", "n grows until this fraction of the window is known", &p.fill.min_known_fraction},
      {"denoise_valid", "also denoise valid pixels in homogeneous regions (4.4)", &p.denoise_valid},
      {"denoise_window", "window of the homogeneous-region denoising", &p.denoise.window},
      {"median_window", "median baseline: window", &p.median.window},
      {"jbf_diameter", "JBF baseline: diameter (px)", &p.jbf.diameter},
      {"jbf_sigma_color", "JBF baseline: colour sigma (8-bit units)", &p.jbf.sigma_color},
      {"jbf_sigma_space", "JBF baseline: spatial sigma (px)", &p.jbf.sigma_space},
      {"guided_radius", "guided baseline: radius (px)", &p.guided.radius},
      {"guided_eps", "guided baseline: regularisation (guide in [0,1])", &p.guided.eps},
  };
}

struct DepthDenoiser::Buffers {
  cv::Mat region, clean_edges, denoised;
  DepthEdgeExtractor edges;
  HomogeneousRegionDenoiser denoiser;
  TrilateralHoleFiller filler;
};

void DepthDenoiser::compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& mask, cv::Mat& depth_out,
                            cv::Mat* edges) const {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) throw InputError("denoise: depth must be CV_32FC1 metres");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != depth_m.size()))
    throw InputError("denoise: colour image must be CV_8UC3 of the depth image's size");
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != depth_m.size()))
    throw InputError("denoise: mask must be CV_8UC1 of the depth image's size");
  const DenoiseMethod method = params_.method;
  const bool needs_color = method == DenoiseMethod::kTrilateral || method == DenoiseMethod::kJointBilateral ||
                           method == DenoiseMethod::kGuided;
  if (needs_color && rgb.empty()) throw InputError("denoise: method '" + toString(method) + "' needs the colour image");

  if (mask.empty() && method != DenoiseMethod::kNone && !params_.fill_beyond_readings) {
    const cv::Rect readings = cv::boundingRect(depth_m > 0.f);  // NaN compares false
    if (readings.area() > 0 && readings.size() != depth_m.size()) {
      // Run on the box of the readings; outside it depth stays a hole and E is empty.
      cv::Mat inner, inner_edges;
      compute(rgb.empty() ? cv::Mat() : rgb(readings).clone(), depth_m(readings).clone(), cv::Mat(), inner,
              edges ? &inner_edges : nullptr);
      depth_out = cv::Mat(depth_m.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
      inner.copyTo(depth_out(readings));
      if (edges) {
        *edges = cv::Mat::zeros(depth_m.size(), CV_8UC1);
        if (!inner_edges.empty()) inner_edges.copyTo((*edges)(readings));
      }
      return;
    }
  }

  Buffers& b = buffers_.get();
  cv::Mat region;
  if (!mask.empty()) {
    const int k = std::max(1, params_.mask_dilation);
    cv::dilate(mask, b.region, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    region = b.region;
  }
  cv::Mat clean_edges;
  if (method == DenoiseMethod::kTrilateral || edges) {
    DepthEdgeParams edge_params = params_.edges;
    edge_params.noisy_depth.canny = edge_params.color.canny;  // 4.2.2: "Canny with the same settings"
    b.edges.setParams(edge_params);
    b.edges.compute(rgb, depth_m, b.clean_edges);
    clean_edges = b.clean_edges;
  }
  cv::Mat result;  // a new image: the caller keeps it while this denoiser moves on to the next frame
  switch (method) {
    case DenoiseMethod::kTrilateral: {
      // Eq. 4.8 fills from D_in (and, by Algorithm 4.1, the pixels filled before): the measured
      // depth, not a denoised copy. Denoising first fed one-sided means into the fill: next to a
      // hole the 3x3 window of a valid pixel holds only the pixels away from the hole, so on a slope
      // its mean is shifted away from the hole's depth, and the fill carried that shift inward
      // (bench denoise, seed 1, with the earlier generator: boundary MAE gain 16.9 -> 18.5 %,
      // MAE 16.8 -> 18.9 %). The valid pixels are denoised all the same (4.4), from the input, as before.
      b.filler.setParams(params_.fill);
      b.filler.compute(rgb, depth_m, clean_edges, result, region);
      HomogeneousRegionDenoiserParams denoise = params_.denoise;
      denoise.kernel = params_.fill.kernel;  // one sigma_d / epsilon for Eq. 4.8 wherever it is used
      if (params_.denoise_valid && denoise.window > 1) {
        b.denoiser.setParams(denoise);
        b.denoiser.compute(rgb, depth_m, clean_edges, b.denoised);
        for (int v = 0; v < result.rows; ++v) {
          const float* d = b.denoised.ptr<float>(v);  // NaN exactly at the input's holes
          float* out = result.ptr<float>(v);
          for (int u = 0; u < result.cols; ++u)
            if (!std::isnan(d[u])) out[u] = d[u];
        }
      }
      break;
    }
    case DenoiseMethod::kJointBilateral:
      JointBilateralHoleFiller(params_.jbf).compute(rgb, depth_m, result, region);
      break;
    case DenoiseMethod::kGuided:
      GuidedHoleFiller(params_.guided).compute(rgb, depth_m, result, region);
      break;
    case DenoiseMethod::kBicubic:
      BicubicHoleFiller(params_.bicubic).compute(depth_m, result, region);
      break;
    case DenoiseMethod::kMedian:
      MedianHoleFiller(params_.median).compute(depth_m, result, region);
      break;
    case DenoiseMethod::kNone:
      result = depth_m.clone();
      break;
  }
  if (!mask.empty()) result.setTo(std::numeric_limits<float>::quiet_NaN(), mask == 0);
  depth_out = result;
  if (edges) *edges = clean_edges.empty() ? cv::Mat() : clean_edges.clone();  // the caller's own copy
}

void DepthDenoiser::compute(const RGBDFrame& in, RGBDFrame& out, cv::Mat* edges) const {
  in.validate("denoise input");
  cv::Mat depth;
  compute(in.rgb, in.depth, in.mask, depth, edges);
  out = in;
  out.depth = depth;
  out.steps.push_back("denoise:" + toString(params_.method));
}

}  // namespace kinect3d
