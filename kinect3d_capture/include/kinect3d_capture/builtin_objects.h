#pragma once
// Objects the turntable simulator can scan without a file, and the procedural texture it paints on
// meshes that have no colour. All built-ins stand upright with +z up, their base at z = 0, centred on
// the z axis, finely tessellated (grids of at most 5 mm, so triangle edges <= 7.1 mm) so that
// per-vertex effects and nearest-vertex searches behave.
#include <cstdint>
#include <string>
#include <vector>

#include "kinect3d_capture/triangle_mesh.h"

namespace kinect3d {

/// A printed cardboard box like the thesis' biscuit box (Fig. 3-13a): 0.16 x 0.06 x 0.22 m, every
/// face covered by a different region of a procedural print (text, logos, stripes).
TriangleMesh makeBiscuitBox(uint64_t seed = 1);
/// A mug (Fig. 3-13d): open cylinder of radius 0.041 m, height 0.098 m, 4 mm wall, inner bottom,
/// and a D-shaped handle; the outside carries a procedural print, the inside is plain white.
TriangleMesh makeMug(uint64_t seed = 1);
/// A closed cylinder like the thesis' nut container (Fig. 3-13b): radius 0.05 m, height 0.14 m,
/// printed side and lid.
TriangleMesh makeTexturedCylinder(uint64_t seed = 1);
/// The same cylinder in one plain colour with no texture at all: nothing for SIFT to match, which
/// the registration tests use to exercise the geometric fall-back.
TriangleMesh makePlainCylinder();

/// Names accepted by makeBuiltinObject: "box", "mug", "cylinder", "plain-cylinder".
std::vector<std::string> builtinObjectNames();
/// Throws InputError listing the known names when `name` is not one of them.
TriangleMesh makeBuiltinObject(const std::string& name, uint64_t seed = 1);

/// A seeded RGB (CV_8UC3) print of `size` x `size` texels: a light background with many
/// high-contrast discs, rectangles, stripes and letters of several sizes and colours. Corners and
/// blobs at scales of 2-40 texels give SIFT distinctive, non-repeating keypoints.
cv::Mat makeProceduralPrint(int size, uint64_t seed);

/// Paints the procedural print on a mesh that has no colours (used for loaded meshes without vertex
/// colours): each triangle is projected along the axis closest to its normal ("box mapping") onto a
/// tiling print at `texel_size` metres per texel. Leaves meshes with vertex colours, a texture or
/// `plain` set unchanged.
void applyProceduralTexture(TriangleMesh* mesh, uint64_t seed, double texel_size = 0.0008);

}  // namespace kinect3d
