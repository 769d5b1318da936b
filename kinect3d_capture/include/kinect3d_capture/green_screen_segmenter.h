#pragma once
// Green-screen object segmentation (thesis 3.2.1): RGB -> HSV, a per-pixel thresholding function
// f(h, s, v) -> alpha, morphological closing of small holes, the largest object component kept, and
// the mask applied to depth (REP 118: invalid outside the object).
#include <string>

#include <opencv2/core.hpp>

#include "kinect3d_capture/rgbd_frame.h"

namespace kinect3d {

enum class SegmentationStatus {
  kOk,            ///< A mask was made.
  kNoBackground,  ///< The image border is not a (green) screen: nothing to key out. No mask is made.
  kNoObject,      ///< Background found but no object component large enough. No mask is made.
};

struct SegmentationResult {
  SegmentationStatus status = SegmentationStatus::kNoBackground;
  /// Says what was found, e.g. "no background found: 12% of the image border has a hue within 30 deg
  /// of 120 deg (needs 50%)".
  std::string message;
  double background_hue = 0;       ///< Degrees: the given hue, or the estimate in automatic mode.
  double border_support = 0;       ///< Fraction of border pixels f classifies as background.
  double background_fraction = 0;  ///< Fraction of all pixels f classifies as background.
  int object_pixels = 0;           ///< Pixels in the final mask.
  bool ok() const { return status == SegmentationStatus::kOk; }
};

/// The thresholding function (Sec. 3.2.1, f(h, s, v) -> alpha), with h in degrees, s and v in [0, 1]:
///
///   alpha = 0 (background)  iff  d(h, h_bg) <= dh  and  s >= s_min  and  s * v >= c_min
///   alpha = 1 (object)      otherwise
///
/// where d is the circular hue distance. Why this is robust to illumination: hue and saturation do not
/// change when the light on the screen gets brighter or dimmer (they are ratios of the RGB channels),
/// so shading and the object's shadow on the screen stay background; only v changes. The chroma term
/// s * v = (max - min) of the RGB channels rejects pixels so dark that their hue is sensor noise, which
/// keeps dark object parts (black, deep shadow on the object) as object rather than guessing.
class GreenScreenSegmenter {
 public:
  struct Parameters {
    /// Screen hue h_bg in degrees (green = 120). Ignored when auto_hue.
    double background_hue = 120.0;
    /// Estimate h_bg from the image border (the screen surrounds the object) instead.
    bool auto_hue = false;
    /// Hues (degrees) an estimated screen may have: yellow-green through blue. Red, orange and brown
    /// (skin, wood, cardboard) are excluded because keying them out would eat typical objects and
    /// because a table or wall of that colour filling the border is not a screen.
    double auto_hue_min = 60.0;
    double auto_hue_max = 270.0;
    /// dh: half-width of the background hue band, degrees. Chroma-key green spans about +-30 deg.
    double hue_tolerance = 30.0;
    /// s_min: minimum saturation of a background pixel (greys and specular highlights are object).
    double min_saturation = 0.25;
    /// c_min: minimum chroma s * v (0.06 = about 15 grey levels between the largest and smallest channel).
    double min_chroma = 0.06;
    /// Width of the border band (fraction of the shorter image side) that must show the screen.
    double border_width = 0.05;
    /// Minimum fraction of the border band classified background for a screen to count as found.
    double min_border_support = 0.5;
    /// Radius (px) of the elliptical structuring element of the morphological closing (0 = none).
    int close_radius = 3;
    /// Keep only the largest 8-connected object component.
    bool largest_component = true;
    /// Smallest object (fraction of the image) reported as kOk.
    double min_object_fraction = 0.001;
  };

  GreenScreenSegmenter() = default;
  explicit GreenScreenSegmenter(const Parameters& parameters) : parameters_(parameters) {}
  void setParameters(const Parameters& parameters) { parameters_ = parameters; }
  const Parameters& parameters() const { return parameters_; }

  /// f(h, s, v) for one pixel against background hue h_bg (degrees): true = object (alpha = 1).
  bool isObject(double h, double s, double v, double background_hue) const;

  /// Estimates the screen hue from the border band: the centre (circular mean) of the densest
  /// 2*dh-wide hue window among chromatic border pixels. Returns false when fewer than
  /// min_border_support of the border pixels fall in that window, or when its centre lies outside
  /// [auto_hue_min, auto_hue_max] (no screen). rgb is CV_8UC3 RGB.
  bool estimateBackgroundHue(const cv::Mat& rgb, double* hue, double* support) const;

  /// Mask (CV_8UC1, 255 = object) of a CV_8UC3 RGB image; the mask is released when !result.ok().
  SegmentationResult computeMask(const cv::Mat& rgb, cv::Mat& mask) const;

  /// Segments a frame: out is in with out.mask set, depth NaN outside the mask and "segmentation"
  /// appended to steps. When no mask is made (see SegmentationStatus), out is in unchanged. Throws
  /// InputError when the frame has no colour image.
  SegmentationResult compute(const RGBDFrame& in, RGBDFrame& out) const;

 private:
  Parameters parameters_;
};

/// Intersection over union of two masks (nonzero = set); 1 when both are empty.
double maskIoU(const cv::Mat& a, const cv::Mat& b);

}  // namespace kinect3d
