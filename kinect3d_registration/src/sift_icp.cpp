#include "kinect3d_registration/sift_icp.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace kinect3d {

namespace {

/// The kept pairs of one iteration (Eq. 3.1 + Eqs. R1-R2), already moved by the current transform.
struct Correspondences {
  std::vector<Eigen::Vector3d> x, q, n;  ///< structural: T p_i, q_i*, n_i* (target normal)
  std::vector<Eigen::Vector3d> fx, fq;   ///< SIFT: T pf_l, qf_l
  std::vector<double> fw;                ///< SIFT: omega_l / W_k (Eq. F1), summing to 1
  std::vector<char> feature_kept;
  RejectionGates gates;
};

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Weighted Kabsch: the rigid motion minimising sum w_j ||R x_j + t - y_j||^2 (both terms of Eq. F1;
/// `alpha` per structural pair, `beta` times fw_l per SIFT pair).
Eigen::Matrix4d weightedKabsch(const Correspondences& c, double alpha, double beta) {
  double wsum = 0.0;
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  auto accumulate = [&](const std::vector<Eigen::Vector3d>& xs, const std::vector<Eigen::Vector3d>& ys,
                        const std::vector<double>* per, double w) {
    for (size_t j = 0; j < xs.size(); ++j) {
      const double wj = per ? w * (*per)[j] : w;
      mx += wj * xs[j];
      my += wj * ys[j];
      wsum += wj;
    }
  };
  accumulate(c.x, c.q, nullptr, alpha);
  accumulate(c.fx, c.fq, &c.fw, beta);
  mx /= wsum;
  my /= wsum;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  auto covariance = [&](const std::vector<Eigen::Vector3d>& xs, const std::vector<Eigen::Vector3d>& ys,
                        const std::vector<double>* per, double w) {
    for (size_t j = 0; j < xs.size(); ++j) H += (per ? w * (*per)[j] : w) * (xs[j] - mx) * (ys[j] - my).transpose();
  };
  covariance(c.x, c.q, nullptr, alpha);
  covariance(c.fx, c.fq, &c.fw, beta);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = my - R * mx;
  return T;
}

/// Normal equations of Eq. F1 with point-to-plane structural rows, linearised about centroid `centre`;
/// rotation columns divided by `rho` (1 for the solve, the RMS radius for the constraint ratio).
void normalEquations(const Correspondences& c, double alpha, double beta, const Eigen::Vector3d& centre, double rho,
                     Eigen::Matrix<double, 6, 6>& H, Eigen::Matrix<double, 6, 1>& g) {
  H.setZero();
  g.setZero();
  for (size_t i = 0; alpha != 0.0 && i < c.x.size(); ++i) {
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = (c.x[i] - centre).cross(c.n[i]) / rho;
    J.tail<3>() = c.n[i];
    const double r = c.n[i].dot(c.x[i] - c.q[i]);
    H.noalias() += alpha * J * J.transpose();
    g.noalias() += alpha * J * r;
  }
  for (size_t l = 0; beta != 0.0 && l < c.fx.size(); ++l) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = -skew(c.fx[l] - centre) / rho;
    J.rightCols<3>().setIdentity();
    H.noalias() += beta * c.fw[l] * J.transpose() * J;
    g.noalias() += beta * c.fw[l] * J.transpose() * (c.fx[l] - c.fq[l]);
  }
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& xs) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& x : xs) m += x;
  return xs.empty() ? m : Eigen::Vector3d(m / static_cast<double>(xs.size()));
}

/// RMS distance of the points from `centre` (at least 1 mm, so a degenerate set still scales).
double rmsRadius(const std::vector<Eigen::Vector3d>& xs, const Eigen::Vector3d& centre) {
  double r2 = 0.0;
  for (const auto& x : xs) r2 += (x - centre).squaredNorm();
  return std::max(1e-3, xs.empty() ? 0.0 : std::sqrt(r2 / static_cast<double>(xs.size())));
}

}  // namespace

double SiftIcp::featureWeight(const SiftIcpParameters& p, int iteration) {
  // Eq. F2
  const double decay = p.weight_decay_iterations > 0 ? std::exp(-(iteration - 1) / p.weight_decay_iterations) : 0.0;
  return p.min_feature_weight + (p.initial_feature_weight - p.min_feature_weight) * decay;
}

void SiftIcp::setInputSource(const ViewCloud::ConstPtr& source) { source_ = source; }

void SiftIcp::setInputTarget(const ViewCloud::ConstPtr& target) {
  target_ = target;
  tree_ = target_ ? std::make_shared<const NearestNeighbourSearch>(*target_) : nullptr;
}

void SiftIcp::setInputTarget(const ViewCloud::ConstPtr& target, const NearestNeighbourSearch::ConstPtr& search) {
  if (target && (!search || search->size() > target->size()))
    throw std::invalid_argument("SiftIcp::setInputTarget: the search was not built over the target cloud");
  target_ = target;
  tree_ = search;
}

void SiftIcp::setFeaturePairs(const std::vector<Eigen::Vector3f>& source_points,
                              const std::vector<Eigen::Vector3f>& target_points, const std::vector<double>& sigma) {
  if (source_points.size() != target_points.size()) throw std::invalid_argument("SiftIcp: feature pair sizes differ");
  if (!sigma.empty() && sigma.size() != source_points.size())
    throw std::invalid_argument("SiftIcp: " + std::to_string(sigma.size()) + " feature sigmas for " +
                                std::to_string(source_points.size()) + " pairs");
  feature_source_ = source_points;
  feature_target_ = target_points;
  feature_weight_.assign(source_points.size(), 1.0);
  for (size_t l = 0; l < sigma.size(); ++l) {
    if (!(sigma[l] > 0.0)) throw std::invalid_argument("SiftIcp: feature pair sigma must be positive");
    feature_weight_[l] = 1.0 / (sigma[l] * sigma[l]);
  }
}

void SiftIcp::compute(const Eigen::Matrix4d& initial, SiftIcpResult& result) const {
  if (!source_ || !target_) throw std::logic_error("SiftIcp::compute: source and target clouds must be set");
  const SiftIcpParameters& p = parameters_;
  result = SiftIcpResult{};
  result.transform = initial;
  result.feature_pairs = p.use_feature_term ? static_cast<int>(feature_source_.size()) : 0;
  if (source_->empty() || target_->empty()) return;

  std::vector<int> samples;
  const size_t stride =
      std::max<size_t>(1, (source_->size() + p.max_source_points - 1) / std::max(1, p.max_source_points));
  for (size_t i = 0; i < source_->size(); i += stride) samples.push_back(static_cast<int>(i));

  const AdaptiveOutlierRejection rejection(p.rejection);
  const double cos_max = std::cos(p.max_normal_angle_deg * M_PI / 180.0);
  const bool use_features = p.use_feature_term && !feature_source_.empty();

  int nn_index;
  float nn_d2;
  // Eq. 3.1 and Eqs. R1-R2 at transform T.
  auto correspond = [&](const Eigen::Matrix4d& T, Correspondences& c) {
    c = Correspondences{};
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = T.topRightCorner<3, 1>();
    std::vector<Eigen::Vector3d> x, q, n;
    std::vector<double> d;
    x.reserve(samples.size());
    for (int i : samples) {
      const ViewPoint& sp = (*source_)[i];
      const Eigen::Vector3d xi = R * sp.getVector3fMap().cast<double>() + t;
      if (!tree_->nearest(xi.cast<float>(), nn_index, nn_d2)) continue;
      const ViewPoint& tp = (*target_)[nn_index];
      const Eigen::Vector3d ni = tp.getNormalVector3fMap().cast<double>();
      if ((R * sp.getNormalVector3fMap().cast<double>()).dot(ni) < cos_max) continue;
      x.push_back(xi);
      q.push_back(tp.getVector3fMap().cast<double>());
      n.push_back(ni);
      d.push_back(std::sqrt(static_cast<double>(nn_d2)));
    }
    std::vector<Eigen::Vector3d> fx;
    std::vector<double> e;
    if (use_features) {
      for (size_t l = 0; l < feature_source_.size(); ++l) {
        fx.push_back(R * feature_source_[l].cast<double>() + t);
        e.push_back((fx.back() - feature_target_[l].cast<double>()).norm());
      }
    }
    std::vector<char> keep_s, keep_f;
    rejection.compute(d, e, keep_s, keep_f, c.gates);
    for (size_t i = 0; i < x.size(); ++i) {
      if (!keep_s[i]) continue;
      c.x.push_back(x[i]);
      c.q.push_back(q[i]);
      c.n.push_back(n[i]);
    }
    c.feature_kept = keep_f;
    double wsum = 0.0;
    for (size_t l = 0; l < fx.size(); ++l) {
      if (!keep_f[l]) continue;
      c.fx.push_back(fx[l]);
      c.fq.push_back(feature_target_[l].cast<double>());
      c.fw.push_back(feature_weight_[l]);
      wsum += feature_weight_[l];
    }
    for (double& w : c.fw) w /= wsum;  // omega_l / W_k
  };

  Eigen::Matrix4d T = initial;
  Correspondences c;
  double w = 0.0;
  for (int k = 1; k <= p.max_iterations; ++k) {
    correspond(T, c);
    if (c.x.size() < 6) break;                     // nothing left to align: not converged
    w = c.fx.empty() ? 0.0 : featureWeight(p, k);  // Eq. F2
    result.weights.push_back(w);
    const double alpha = (1.0 - w) / c.x.size();  // Eq. F1, structural share
    const double beta = c.fx.empty() ? 0.0 : w;   // Eq. F1, SIFT share (fw_l = omega_l / W_k sum to 1)
    Eigen::Matrix4d update;
    if (p.metric == IcpMetric::kPointToPoint) {
      update = weightedKabsch(c, alpha, beta);
    } else {
      const Eigen::Vector3d centre = centroid(c.x);
      Eigen::Matrix<double, 6, 6> H;
      Eigen::Matrix<double, 6, 1> g;
      normalEquations(c, alpha, beta, centre, 1.0, H, g);
      // A whisper of damping keeps a surface that does not fix some motion (no SIFT pairs on a
      // cylinder) from producing a huge step along it; the constraint ratio reports that case.
      H.diagonal().array() += 1e-9 * H.trace();
      const Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-g);
      const Eigen::Vector3d omega = xi.head<3>();
      const double angle = omega.norm();
      const Eigen::Matrix3d R =
          angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
      update.setIdentity();
      update.topLeftCorner<3, 3>() = R;
      update.topRightCorner<3, 1>() = centre + xi.tail<3>() - R * centre;
    }
    T = update * T;
    result.iterations = k;
    const double rotation = Eigen::AngleAxisd(Eigen::Matrix3d(update.topLeftCorner<3, 3>())).angle();
    const double translation = update.topRightCorner<3, 1>().norm();
    if (rotation < p.rotation_epsilon && translation < p.translation_epsilon) {
      result.converged = true;
      break;
    }
  }
  result.transform = T;

  // Final state: the gates, kept sets and constraint ratio at the result.
  correspond(T, c);
  result.gates = c.gates;
  result.structural_inliers = static_cast<int>(c.x.size());
  result.feature_inliers = static_cast<int>(c.fx.size());
  result.feature_inlier = c.feature_kept;
  if (c.x.size() >= 6) {
    const Eigen::Vector3d centre = centroid(c.x);
    const double rho = rmsRadius(c.x, centre);
    const double wf = c.fx.empty() ? 0.0 : (w > 0 ? w : p.min_feature_weight);
    Eigen::Matrix<double, 6, 6> H;
    Eigen::Matrix<double, 6, 1> g;
    normalEquations(c, (1.0 - wf) / c.x.size(), c.fx.empty() ? 0.0 : wf, centre, 1.0, H, g);
    result.hessian = H;
    result.hessian_centre = centre;
    normalEquations(c, (1.0 - wf) / c.x.size(), c.fx.empty() ? 0.0 : wf, centre, rho, H, g);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
    const Eigen::Matrix<double, 6, 1> v = eig.eigenvectors().col(0);
    result.weakest_motion << v.head<3>() / rho, v.tail<3>();
    // E(T) of Eq. D1 with fresh nearest neighbours; SIFT pairs: those kept at the result.
    const float max_d2 = static_cast<float>(p.rejection.max_distance * p.rejection.max_distance);
    auto cost = [&](const Eigen::Matrix4d& X) {
      const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
      const Eigen::Vector3d t = X.topRightCorner<3, 1>();
      double structural = 0.0, feature = 0.0;
      int ns = 0, nf = 0;
      double feature_weights = 0.0;
      for (int i : samples) {
        const ViewPoint& sp = (*source_)[i];
        const Eigen::Vector3d xi = R * sp.getVector3fMap().cast<double>() + t;
        if (!tree_->nearest(xi.cast<float>(), max_d2, nn_index, nn_d2)) continue;
        const ViewPoint& tp = (*target_)[nn_index];
        const Eigen::Vector3d ni = tp.getNormalVector3fMap().cast<double>();
        if ((R * sp.getNormalVector3fMap().cast<double>()).dot(ni) < cos_max) continue;
        const double r = ni.dot(xi - tp.getVector3fMap().cast<double>());
        structural += r * r;
        ++ns;
      }
      for (size_t l = 0; l < c.feature_kept.size(); ++l) {
        if (!c.feature_kept[l]) continue;
        feature += feature_weight_[l] *
                   (R * feature_source_[l].cast<double>() + t - feature_target_[l].cast<double>()).squaredNorm();
        feature_weights += feature_weight_[l];
        ++nf;
      }
      return (ns ? (1.0 - wf) * structural / ns : 0.0) + (nf ? wf * feature / feature_weights : 0.0);
    };
    const double base = cost(T);
    const double delta = p.constraint_displacement;
    double constraint = std::numeric_limits<double>::infinity();
    for (double s : {delta, -delta}) {
      const Eigen::Vector3d omega = s * v.head<3>() / rho;
      const double angle = omega.norm();
      Eigen::Matrix4d D = Eigen::Matrix4d::Identity();
      D.topLeftCorner<3, 3>() =
          angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
      D.topRightCorner<3, 1>() = centre + s * v.tail<3>() - D.topLeftCorner<3, 3>() * centre;
      constraint = std::min(constraint, (cost(D * T) - base) / (delta * delta));  // Eq. D1
    }
    result.constraint_ratio = std::max(0.0, constraint);
  }

  // Fitness and RMSE: plain nearest-neighbour distances of the (sampled) source at the result.
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const double limit2 = p.fitness_distance * p.fitness_distance;
  size_t close = 0;
  double sse = 0.0;
  for (int i : samples) {
    const Eigen::Vector3f query = (R * (*source_)[i].getVector3fMap().cast<double>() + t).cast<float>();
    if (!tree_->nearest(query, static_cast<float>(limit2), nn_index, nn_d2)) continue;
    ++close;
    sse += nn_d2;
  }
  result.fitness = static_cast<double>(close) / samples.size();
  result.rmse = close ? std::sqrt(sse / close) : 0.0;
}

}  // namespace kinect3d
