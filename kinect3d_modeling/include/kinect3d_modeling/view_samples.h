#pragma once
// What one processed view tells the model, pixel by pixel, through the sensor model: depth-edge and
// flying-pixel removal, a normal, and the weight 1 / sigma(p)^2 of each reading from DepthNoiseModel
// (axial noise sigma_z(z), quantisation, and the footprint growing as 1 / cos(theta) at incidence theta;
// Nguyen et al. 2012). Both fusions (points and TSDF) read the same samples.
//
// Sampling-aware: a super-resolved frame (RGBDFrame::steps "superres_x<k>_...") has k^2 pixels per sensor
// reading, interpolated and so correlated, not independent. Edges are tested over k pixels (one sensor
// pixel), the margins grow to k pixels per sensor pixel, and each pixel weighs 1 / k^2 of a reading, so a
// x2 view carries the information of the sensor's view and not four times more.
#include <vector>

#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/depth_noise_model.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct ViewSamplingParameters {
  DepthNoiseModel noise = DepthNoiseModel::kinect1();
  /// A depth edge: two pixels one sensor pixel apart differ by more than edge_jump * z + edge_sigmas *
  /// sigma_z(z) (a surface seen at 80 degrees rises ~5.7 footprints per pixel, 0.011 z at f = 525 px).
  double edge_jump = 0.02;
  double edge_sigmas = 4.0;
  /// Sensor pixels removed on each side of a depth edge and inside the border of the object (silhouette:
  /// mixed and flying pixels of time-of-flight sensors, interpolated depth of super-resolution). 0 keeps them.
  int edge_margin = 2;
  /// Readings at incidence |cos theta| below this are dropped (grazing: biased, footprint > 5 pixels).
  double min_incidence = 0.2;
  /// Half-width (sensor pixels) of the window whose depths give the normal.
  int normal_window = 3;
};

/// The samples of one view: in the view's optical frame, organised like the frame's depth.
struct ViewSamples {
  cv::Mat depth;             ///< CV_32F metres; NaN where removed (edge, flying pixel, grazing) or unmeasured.
  cv::Mat normals;           ///< CV_32FC3 unit normal facing the camera (NaN where depth is NaN).
  cv::Mat weight;            ///< CV_32F 1 / sigma(p)^2 (m^-2) divided by factor^2; 0 where depth is NaN.
  int factor = 1;            ///< Super-resolution factor of the frame (1 = sensor pixels).
  double focal_native = 0;   ///< Focal length (px) of the sensor grid: frame fx / factor.
  size_t removed_edges = 0;  ///< Pixels removed as depth-edge / flying / silhouette pixels.
};

class ViewSampler {
 public:
  ViewSampler() = default;
  explicit ViewSampler(const ViewSamplingParameters& parameters) : parameters_(parameters) {}
  const ViewSamplingParameters& parameters() const { return parameters_; }

  /// Throws InputError when the frame is invalid (RGBDFrame::validate).
  void compute(const RGBDFrame& frame, ViewSamples& samples) const;

  /// The kept samples as points of the view's optical frame with colour and normal; `weights` gets one
  /// weight per point.
  static void toCloud(const RGBDFrame& frame, const ViewSamples& samples, ViewCloud& cloud,
                      std::vector<float>& weights);

 private:
  ViewSamplingParameters parameters_;
};

}  // namespace kinect3d
