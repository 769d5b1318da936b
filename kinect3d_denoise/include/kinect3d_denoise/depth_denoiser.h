#pragma once
// The denoise stage: one entry point over the thesis' method (chapter 4: clean depth edges, then
// edge/colour-aware trilateral hole filling and denoising) and the baselines it is compared with.
// With a segmentation mask only holes inside the object's dilated mask are filled and the depth
// is returned masked; without one the whole image is processed.
#include <string>
#include <variant>
#include <vector>

#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_denoise/bicubic_hole_filler.h"
#include "kinect3d_denoise/depth_edge_extractor.h"
#include "kinect3d_denoise/guided_hole_filler.h"
#include "kinect3d_denoise/homogeneous_region_denoiser.h"
#include "kinect3d_denoise/joint_bilateral_hole_filler.h"
#include "kinect3d_denoise/median_hole_filler.h"
#include "kinect3d_denoise/scratch.h"
#include "kinect3d_denoise/trilateral_hole_filler.h"

namespace kinect3d {

enum class DenoiseMethod { kTrilateral, kJointBilateral, kGuided, kBicubic, kMedian, kNone };

/// "trilateral", "jbf", "guided", "bicubic", "median", "none".
std::string toString(DenoiseMethod method);
/// Inverse of toString; throws InputError listing the valid names.
DenoiseMethod denoiseMethodFromString(const std::string& name);
/// Every method, in the order above.
std::vector<DenoiseMethod> allDenoiseMethods();

struct DepthDenoiserParams {
  DenoiseMethod method = DenoiseMethod::kTrilateral;
  DepthEdgeParams edges;                    ///< 4.2.1-4.2.3
  bool denoise_valid = true;                ///< Trilateral: also denoise valid pixels (4.4) ...
  HomogeneousRegionDenoiserParams denoise;  ///< ... with these settings, before filling.
  TrilateralHoleFillerParams fill;          ///< 4.2.4, Algorithm 4.1
  MedianHoleFillerParams median;
  JointBilateralHoleFillerParams jbf;
  GuidedHoleFillerParams guided;
  BicubicHoleFillerParams bicubic;
  int mask_dilation = 7;  ///< With a mask: holes are filled within the mask dilated by this square (px).
  /// Without a mask, holes outside the bounding box of the valid readings are left as holes: whole rows
  /// and columns along the border without a single reading lie outside the depth camera's view (the
  /// band registration to the colour camera leaves, ~30 px on a Kinect v1), with no depth beyond them
  /// to fill from, so a fill there is an extrapolation, not a measurement repaired. The method runs on
  /// that box only. True fills them like any hole.
  bool fill_beyond_readings = false;
};

/// One tunable of DepthDenoiserParams by name: the single table the CLI options, the node's ROS
/// parameters, dynamic_reconfigure and launch/config/denoise.yaml all follow, so their names agree.
struct DenoiseParamRef {
  std::string name;
  std::string doc;
  std::variant<double*, int*, bool*> value;
};
/// Every numeric / boolean parameter of `params` (the method is a string, see toString()).
std::vector<DenoiseParamRef> denoiseParamTable(DepthDenoiserParams& params);

/// Keep one DepthDenoiser for a stream of frames: the trilateral method's intermediate images and
/// bookkeeping are kept from one compute() to the next (see scratch.h), which at 640x480 is a good
/// part of its time. One object must not compute on two threads at once; copies are independent.
/// Measured (kinect3d bench denoise, one core of the shared 2-core machine): see README (denoise).
class DepthDenoiser {
 public:
  DepthDenoiser() = default;
  explicit DepthDenoiser(const DepthDenoiserParams& params) : params_(params) {}
  void setParams(const DepthDenoiserParams& params) { params_ = params; }
  const DepthDenoiserParams& params() const { return params_; }

  /// rgb: CV_8UC3 (may be empty for median, bicubic, none); depth_m: CV_32FC1, NaN = hole; mask:
  /// CV_8UC1 255 = object, or empty. depth_out: CV_32FC1, NaN = hole (and outside the mask).
  /// edges (optional): the clean depth edge image E (computed for every method when asked for).
  void compute(const cv::Mat& rgb, const cv::Mat& depth_m, const cv::Mat& mask, cv::Mat& depth_out,
               cv::Mat* edges = nullptr) const;

  /// The same on a frame: output = input with the new depth and the step appended.
  void compute(const RGBDFrame& in, RGBDFrame& out, cv::Mat* edges = nullptr) const;

 private:
  struct Buffers;
  DepthDenoiserParams params_;
  Scratch<Buffers> buffers_;
};

}  // namespace kinect3d
