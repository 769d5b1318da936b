#include "kinect3d_modeling/weighted_mls.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <pcl/search/kdtree.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void WeightedMovingLeastSquares::compute(const ViewCloud::ConstPtr& cloud, const std::vector<float>& weights,
                                         const pcl::Indices& queries, ViewCloud& out, std::vector<int>* from) const {
  const WeightedMlsParameters& P = parameters_;
  if (!cloud) throw InputError("weighted MLS: no input cloud");
  if (weights.size() != cloud->size())
    throw InputError("weighted MLS: " + std::to_string(weights.size()) + " weights for " +
                     std::to_string(cloud->size()) + " points");
  if (!(P.radius > 0))
    throw InputError("weighted MLS: the radius must be positive (got " + std::to_string(P.radius) + ")");
  if (P.polynomial_order < 0 || P.polynomial_order > 4)
    throw InputError("weighted MLS: polynomial order must be 0 to 4 (got " + std::to_string(P.polynomial_order) + ")");
  pcl::Indices all;
  if (queries.empty()) {
    all.resize(cloud->size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<pcl::index_t>(i);
  }
  const pcl::Indices& q_indices = queries.empty() ? all : queries;
  for (const pcl::index_t i : q_indices) {
    if (i < 0 || static_cast<size_t>(i) >= cloud->size())
      throw InputError("weighted MLS: query index " + std::to_string(i) + " is outside the cloud");
  }
  out.clear();
  if (from) from->clear();
  if (cloud->empty() || q_indices.empty()) return;

  // Monomials u^a v^b with a + b <= order; coordinates in units of the radius so the normal equations stay
  // well conditioned. Term 0 is the constant, terms 1 and 2 are u and v (order >= 1).
  const int order = P.polynomial_order;
  std::vector<std::pair<int, int>> terms;
  for (int d = 0; d <= order; ++d)
    for (int a = d; a >= 0; --a) terms.emplace_back(a, d - a);
  const int m = static_cast<int>(terms.size());

  pcl::search::KdTree<ViewPoint> tree(false);  // unsorted: the sums do not depend on the order
  tree.setInputCloud(cloud);
  const double h2 = P.radius * P.radius, inv_h = 1.0 / P.radius;
  out.resize(q_indices.size());

#pragma omp parallel num_threads(std::max(1, P.threads))
  {
    pcl::Indices nn;
    std::vector<float> d2;
    std::vector<double> theta;
    Eigen::MatrixXd A(m, m);
    Eigen::VectorXd b(m), row(m);
    std::vector<double> pu(order + 1), pv(order + 1);
#pragma omp for schedule(dynamic, 256)
    for (int k = 0; k < static_cast<int>(q_indices.size()); ++k) {
      const ViewPoint& query = (*cloud)[q_indices[k]];
      ViewPoint& result = out[k];
      result = query;
      const Eigen::Vector3d q = query.getVector3fMap().cast<double>();
      Eigen::Vector3d point = q, normal(0, 0, 0);
      do {  // one fit; `break` leaves the query as it is
        tree.radiusSearch(query, P.radius, nn, d2);
        // The local plane: weighted centroid and covariance.
        double sw = 0;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        theta.resize(nn.size());
        int used = 0;
        const Eigen::Vector3f qn_in = query.getNormalVector3fMap();
        const bool filter_normals = P.min_normal_agreement > -1.0 && qn_in.allFinite() && qn_in.squaredNorm() > 0.5f;
        for (size_t j = 0; j < nn.size(); ++j) {
          theta[j] = weights[nn[j]] * std::exp(-d2[j] / h2);
          if (filter_normals && !((*cloud)[nn[j]].getNormalVector3fMap().dot(qn_in) >= P.min_normal_agreement))
            theta[j] = 0;
          if (!(theta[j] > 0)) continue;
          sw += theta[j];
          c += theta[j] * (*cloud)[nn[j]].getVector3fMap().cast<double>();
          ++used;
        }
        if (used < 3 || !(sw > 0)) break;
        c /= sw;
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        for (size_t j = 0; j < nn.size(); ++j) {
          if (!(theta[j] > 0)) continue;
          const Eigen::Vector3d e = (*cloud)[nn[j]].getVector3fMap().cast<double>() - c;
          C.noalias() += theta[j] * e * e.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
        Eigen::Vector3d n = eig.eigenvectors().col(0);
        if (!n.allFinite()) break;
        const Eigen::Vector3d o = q - (q - c).dot(n) * n;
        const Eigen::Vector3d u_axis = n.unitOrthogonal(), v_axis = n.cross(u_axis);
        point = o, normal = n;
        if (order > 0 && used >= 2 * m) {
          // Heights above the plane by weighted least squares, the Gaussian now about the projected query.
          A.setZero();
          b.setZero();
          for (size_t j = 0; j < nn.size(); ++j) {
            if (!(theta[j] > 0)) continue;
            const Eigen::Vector3d e = (*cloud)[nn[j]].getVector3fMap().cast<double>() - o;
            const double w = weights[nn[j]] * std::exp(-e.squaredNorm() / h2);
            const double u = e.dot(u_axis) * inv_h, v = e.dot(v_axis) * inv_h, f = e.dot(n);
            pu[0] = pv[0] = 1;
            for (int a = 1; a <= order; ++a) pu[a] = pu[a - 1] * u, pv[a] = pv[a - 1] * v;
            for (int t = 0; t < m; ++t) row[t] = pu[terms[t].first] * pv[terms[t].second];
            A.selfadjointView<Eigen::Lower>().rankUpdate(row, w);
            b.noalias() += (w * f) * row;
          }
          const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);  // reads the lower triangle
          if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.rcond() > 1e-9) {
            const Eigen::VectorXd g = ldlt.solve(b);
            if (g.allFinite()) {
              point = o + g[0] * n;
              normal = (n - (g[1] * inv_h) * u_axis - (g[2] * inv_h) * v_axis).normalized();
            }
          }
        }
      } while (false);
      if (!(normal.squaredNorm() > 0)) continue;
      const Eigen::Vector3f qn = query.getNormalVector3fMap();
      if (qn.allFinite() && qn.cast<double>().dot(normal) < 0) normal = -normal;
      result.getVector3fMap() = point.cast<float>();
      result.getNormalVector3fMap() = normal.cast<float>();
    }
  }
  if (from) {
    from->resize(q_indices.size());
    for (size_t k = 0; k < q_indices.size(); ++k) (*from)[k] = q_indices[k];
  }
  out.width = static_cast<uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
}

}  // namespace kinect3d
