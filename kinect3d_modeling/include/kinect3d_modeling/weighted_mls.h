#pragma once
// Moving Least Squares (thesis 3.3.1, eq. 3.5; Alexa et al. 2003, Levin's projection) over points that carry
// a confidence: each point's term in the local plane and in the polynomial fit is weighted by its confidence
// times the Gaussian theta(d) = exp(-d^2 / h^2) of its distance to the query (h = the radius, PCL's default).
//
// Why not pcl::MovingLeastSquares: it weighs every neighbour alike (theta only, no per-point weight, and an
// unweighted plane). The fused points are voxel averages of the views' readings; a voxel holding many
// confident readings (on the surface) and one holding a stray reading or two (the noise's tails, a shell
// around the surface that fills in as views are added) count the same there, so the fit does not get
// better with more views. Weighted by the voxel's summed 1 / sigma^2, the fit is that of every reading
// behind the voxels (the weighted sums of positions are the same), and its noise falls with the readings.
//
// The fit at a query q: the weighted centroid c and the plane normal n (smallest eigenvector of the
// weighted covariance) of the neighbours within the radius; q projected on that plane gives the origin o;
// the heights f_i = n.(p_i - o) are fitted by a polynomial g(u, v) of the given order by weighted least
// squares; the result is o + g(0, 0) n with the normal of g at (0, 0). Too few neighbours for the
// polynomial (or a singular fit) fall back to the plane; a query with fewer than three neighbours is kept
// as it is (normal and position unchanged). Neighbours facing another way than the query (min_normal_agreement)
// belong to another surface (the other side of a thin wall) and take no part.
//
// What is left of the model's inward offset (README, "Signed error"): readings displaced along the normal by
// their noise e cover the parallel surface's area A (1 + k1 e)(1 + k2 e), so per volume the noise shell of a
// convex surface is denser inside, and a neighbourhood fixed in space (the radius search and the Gaussian)
// holds more readings at e < 0 than at e > 0: the fit sits about -s^2 (k1 + k2) inside (s the readings'
// noise). Not corrected here: adding back s^2 times the fit's curvature, tried, doubled a noisy plane's error.
#include <vector>

#include <pcl/types.h>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct WeightedMlsParameters {
  /// Neighbourhood radius h (metres), also the Gaussian's width.
  double radius = 0.006;
  /// Order of g: 0 = the plane only, 1 = a tilted plane, 2 = quadric (the thesis' and PCL's default).
  int polynomial_order = 2;
  /// Neighbours whose normal makes a cosine below this with the query's normal take no part (the query has
  /// a normal, the neighbours' face the same side: the fused points' normals face the cameras, out of the
  /// material). A thin wall's other side, 4 mm away under a 5.75-8.25 mm radius (the mug's rim and walls, a
  /// handle), the far side of an ear, is another surface: fitted with it, the model cut through the wall
  /// (mug, ideal depth: the fused points 0.23 mm rms, after MLS 0.69 mm). 0.5 = 60 degrees: a surface bends
  /// less than that over the radius wherever the radius resolves it. <= -1 keeps every neighbour.
  double min_normal_agreement = 0.5;
  /// Threads of the per-query fits.
  int threads = 2;
};

class WeightedMovingLeastSquares {
 public:
  WeightedMovingLeastSquares() = default;
  explicit WeightedMovingLeastSquares(const WeightedMlsParameters& parameters) : parameters_(parameters) {}
  const WeightedMlsParameters& parameters() const { return parameters_; }
  void setRadius(double radius) { parameters_.radius = radius; }
  void setPolynomialOrder(int order) { parameters_.polynomial_order = order; }
  void setThreads(int threads) { parameters_.threads = threads; }

  /// Fits at each point of `cloud` listed in `queries` (all points when empty) with `weights` (one per
  /// point of `cloud`, >= 0; a point of weight 0 takes no part) and writes the projected points, in the
  /// order of `queries`, into `out`: the query's colour, the fit's position and unit normal (its sign: that
  /// of the query's normal when the query has one). `from` (optional) gets the query index of each output.
  /// Throws InputError when `weights` does not match the cloud, a query is out of range, or the radius is
  /// not positive.
  void compute(const ViewCloud::ConstPtr& cloud, const std::vector<float>& weights, const pcl::Indices& queries,
               ViewCloud& out, std::vector<int>* from = nullptr) const;

 private:
  WeightedMlsParameters parameters_;
};

}  // namespace kinect3d
