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
// as it is (normal and position unchanged).
#include <vector>

#include <pcl/types.h>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct WeightedMlsParameters {
  /// Neighbourhood radius h (metres), also the Gaussian's width.
  double radius = 0.006;
  /// Order of g: 0 = the plane only, 1 = a tilted plane, 2 = quadric (the thesis' and PCL's default).
  int polynomial_order = 2;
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
