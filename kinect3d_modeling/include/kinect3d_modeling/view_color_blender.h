#pragma once
// Vertex colours blended from the views that see each vertex (issue 12, part 3), with the final poses.
// The thesis colours its mesh from the fused points (3.3.2); every point then carries the colour of
// whichever view's pixels fell into its voxel, seams and highlights included. Here each vertex is
// projected into every view and its colour taken from the images:
//  - visibility: in front of the camera, inside the image and the view's object mask, facing the camera
//    (cos of the angle between the vertex normal and the ray to the camera >= min_cos), and not occluded:
//    the view's own depth at that pixel must agree with the vertex depth within occlusion_tolerance
//    (a shadow-map test against the measured depth), with valid depth on the whole (2r+1)^2 window around
//    it so silhouette pixels, which mix the object and the green screen, are not used;
//  - weight (Buehler et al., "Unstructured Lumigraph Rendering", SIGGRAPH 2001, and the view-dependent
//    texture-mapping weights of Debevec et al. 1996): cos^angle_power of the viewing angle, times
//    (reference_distance / distance)^2 for the pixel footprint on the surface;
//  - robust blend: per-channel weighted median of the samples, samples farther than
//    max(outlier_floor, outlier_k x weighted median absolute deviation) from it (in RGB) rejected as a
//    highlight or a mis-segmented pixel, then the weighted mean of the rest.
// ColorBlendMode::kNearestView keeps instead the colour of the single best-weighted view (the "best
// view" texture selection of view-based texturing), for comparison.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

enum class ColorBlendMode {
  kBlend,        ///< Robust weighted blend of every view that sees the vertex (the default).
  kNearestView,  ///< Colour of the best-weighted view only.
  kFused,        ///< Keep the colours the fused points brought (no re-colouring).
};
/// "blend", "nearest", "fused"; throws InputError naming the value.
ColorBlendMode parseColorBlendMode(const std::string& name);
std::string toString(ColorBlendMode mode);

struct ViewColorBlenderParameters {
  ColorBlendMode mode = ColorBlendMode::kBlend;
  /// A view sees a vertex only if its depth image agrees within this (metres): ~3 sigma of Kinect v1 depth
  /// at 0.8 m plus a registration error of a millimetre or two.
  float occlusion_tolerance = 0.006f;
  /// Views at grazing incidence are dropped (cos below this, ~78 degrees) and down-weighted above it.
  float min_cos = 0.2f;
  float angle_power = 2.0f;
  /// Distance at which the distance weight is 1 (metres); weight (reference_distance / d)^2.
  float reference_distance = 0.8f;
  /// Half-size (pixels) of the window around the projected pixel that must hold valid, unoccluded depth
  /// inside the mask; 0 checks the pixel alone.
  int edge_window = 1;
  /// Outlier rejection around the weighted median: RGB distance above max(outlier_floor,
  /// outlier_k x weighted median absolute deviation) is rejected (8-bit units).
  float outlier_k = 3.0f;
  float outlier_floor = 20.0f;
};

/// One view as the blender needs it: the processed frame (rgb, depth in metres, mask, intrinsics) and its
/// final pose (view optical frame -> object).
struct ColorView {
  std::shared_ptr<const RGBDFrame> frame;
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
};

struct ColorBlendStats {
  size_t vertices = 0;
  size_t coloured = 0;          ///< Vertices re-coloured from at least one view.
  size_t unseen = 0;            ///< Seen by no view: kept their fused colour.
  double mean_views = 0.0;      ///< Views per coloured vertex (after visibility).
  size_t rejected_samples = 0;  ///< Samples dropped as outliers.
  size_t occluded_samples = 0;  ///< Projections rejected by the depth test.
};

class ViewColorBlender {
 public:
  ViewColorBlender() = default;
  explicit ViewColorBlender(const ViewColorBlenderParameters& parameters) : parameters_(parameters) {}
  const ViewColorBlenderParameters& parameters() const { return parameters_; }

  /// Re-colours `vertices` (object frame, with normals pointing out of the surface towards the cameras)
  /// from `views`. Views without a frame, colour or depth are skipped. Throws InputError when a frame's
  /// images do not match its intrinsics.
  void compute(const std::vector<ColorView>& views, ViewCloud& vertices, ColorBlendStats* stats = nullptr) const;

 private:
  ViewColorBlenderParameters parameters_;
};

}  // namespace kinect3d
