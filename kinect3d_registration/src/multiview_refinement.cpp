#include "kinect3d_registration/multiview_refinement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <pcl/common/point_tests.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace kinect3d {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

double rotationDeg(const Eigen::Matrix4d& t) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(t.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// A surface correspondence in the target frame: `moving` moves with the source (i's point, or the
/// point of i nearest to one of j's), `fixed` and `normal` stay; `sigma` the pair's noise.
struct SurfacePair {
  Eigen::Vector3d moving, fixed, normal;
  double distance, sigma;
};

/// Evenly spaced indices of the cloud's finite points, at most `count`.
std::vector<int> evenSample(const ViewCloud& cloud, int count) {
  std::vector<int> finite;
  finite.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    if (pcl::isFinite(cloud[i]) && std::isfinite(cloud[i].normal_x)) finite.push_back(static_cast<int>(i));
  if (count <= 0 || static_cast<int>(finite.size()) <= count) return finite;
  std::vector<int> out;
  out.reserve(count);
  const double stride = static_cast<double>(finite.size()) / count;
  for (int k = 0; k < count; ++k) out.push_back(finite[static_cast<size_t>(k * stride)]);
  return out;
}

}  // namespace

void MultiViewRefinement::setInputViews(const std::vector<ViewCloud::ConstPtr>& clouds,
                                        const std::vector<NearestNeighbourSearch::ConstPtr>& searches) {
  clouds_ = clouds;
  searches_ = searches;
  searches_.resize(clouds_.size());
  for (size_t i = 0; i < clouds_.size(); ++i)
    if (clouds_[i] && !searches_[i]) searches_[i] = std::make_shared<const NearestNeighbourSearch>(*clouds_[i]);
}

bool MultiViewRefinement::pairEdge(const MultiViewPair& pair, const Eigen::Matrix4d& source_to_target,
                                   PoseGraphEdge& edge, double* rmse) const {
  const MultiViewRefinementParameters& p = parameters_;
  const int n = static_cast<int>(clouds_.size());
  if (pair.source < 0 || pair.source >= n || pair.target < 0 || pair.target >= n || !clouds_[pair.source] ||
      !clouds_[pair.target])
    throw std::invalid_argument("MultiViewRefinement: a pair names a view without a cloud");
  const ViewCloud& src = *clouds_[pair.source];
  const ViewCloud& tgt = *clouds_[pair.target];
  const NearestNeighbourSearch& src_search = *searches_[pair.source];
  const NearestNeighbourSearch& tgt_search = *searches_[pair.target];
  const Eigen::Matrix4d& X = source_to_target;
  const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = X.topRightCorner<3, 1>();
  const Eigen::Matrix4d Xinv = X.inverse();
  const Eigen::Matrix3d Ri = Xinv.topLeftCorner<3, 3>();
  const Eigen::Vector3d ti = Xinv.topRightCorner<3, 1>();
  const double cos_max = std::cos(p.max_normal_angle_deg * M_PI / 180.0);

  std::vector<SurfacePair> candidates;
  candidates.reserve(2 * p.points_per_direction);
  int index;
  float d2;
  // i's points in j.
  for (int k : evenSample(src, p.points_per_direction)) {
    const ViewPoint& sp = src[k];
    const Eigen::Vector3d x = R * sp.getVector3fMap().cast<double>() + t;
    if (!tgt_search.nearest(x.cast<float>(), index, d2)) continue;
    const ViewPoint& tp = tgt[index];
    const Eigen::Vector3d nt = tp.getNormalVector3fMap().cast<double>();
    if ((R * sp.getNormalVector3fMap().cast<double>()).dot(nt) < cos_max) continue;
    candidates.push_back({x, tp.getVector3fMap().cast<double>(), nt, std::sqrt(static_cast<double>(d2)),
                          p.noise.pairSigma(sp.z, tp.z, p.focal_px)});
  }
  // j's points in i: the point of i found moves with the source, the normal is i's, moved into j.
  for (int k : evenSample(tgt, p.points_per_direction)) {
    const ViewPoint& tp = tgt[k];
    const Eigen::Vector3d y = Ri * tp.getVector3fMap().cast<double>() + ti;
    if (!src_search.nearest(y.cast<float>(), index, d2)) continue;
    const ViewPoint& sp = src[index];
    const Eigen::Vector3d ns = R * sp.getNormalVector3fMap().cast<double>();
    if (ns.dot(tp.getNormalVector3fMap().cast<double>()) < cos_max) continue;
    candidates.push_back({R * sp.getVector3fMap().cast<double>() + t, tp.getVector3fMap().cast<double>(), ns,
                          std::sqrt(static_cast<double>(d2)), p.noise.pairSigma(sp.z, tp.z, p.focal_px)});
  }
  std::vector<double> distances, feature_distances;
  for (const SurfacePair& c : candidates) distances.push_back(c.distance);
  std::vector<Eigen::Vector3d> fx, fq;
  for (size_t l = 0; l < pair.feature_source.size(); ++l) {
    fx.push_back(R * pair.feature_source[l].cast<double>() + t);
    fq.push_back(pair.feature_target[l].cast<double>());
    feature_distances.push_back((fx.back() - fq.back()).norm());
  }
  std::vector<char> keep_s, keep_f;
  RejectionGates gates;
  AdaptiveOutlierRejection(p.rejection).compute(distances, feature_distances, keep_s, keep_f, gates);

  // Kept pairs, their centroid (the motion's centre) and RMS distance.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double sum_d2 = 0.0;
  int kept = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (!keep_s[k]) continue;
    centre += candidates[k].moving;
    sum_d2 += candidates[k].distance * candidates[k].distance;
    ++kept;
  }
  if (kept < p.min_correspondences) return false;
  centre /= kept;
  const double pair_rmse = std::sqrt(sum_d2 / kept);
  if (rmse) *rmse = pair_rmse;

  // Eq. M1 linearised: weights (noise, Huber), each term normalised to sum 1.
  Matrix6d Hs = Matrix6d::Zero(), Hf = Matrix6d::Zero();
  Vector6d gs = Vector6d::Zero(), gf = Vector6d::Zero();
  double ws = 0.0, wf = 0.0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (!keep_s[k]) continue;
    const SurfacePair& c = candidates[k];
    const double r = c.normal.dot(c.moving - c.fixed);
    const double z = std::abs(r) / c.sigma;
    const double w = (z <= p.huber_sigmas ? 1.0 : p.huber_sigmas / z) / (c.sigma * c.sigma);
    Vector6d J;
    J.head<3>() = (c.moving - centre).cross(c.normal);
    J.tail<3>() = c.normal;
    Hs.noalias() += w * J * J.transpose();
    gs.noalias() += w * J * r;
    ws += w;
  }
  for (size_t l = 0; l < fx.size(); ++l) {
    if (!keep_f[l]) continue;
    const double sigma = l < pair.feature_sigma.size() && pair.feature_sigma[l] > 0 ? pair.feature_sigma[l] : 0.002;
    const Eigen::Vector3d e = fx[l] - fq[l];
    const double z = e.norm() / sigma;
    const double w = (z <= p.huber_sigmas ? 1.0 : p.huber_sigmas / z) / (sigma * sigma);
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = -skew(fx[l] - centre);
    J.rightCols<3>().setIdentity();
    Hf.noalias() += w * J.transpose() * J;
    gf.noalias() += w * J.transpose() * e;
    wf += w;
  }
  const double share = wf > 0 ? p.feature_weight : 0.0;
  const double sigma = std::max(p.min_sigma, pair_rmse);
  const double scale = p.effective_samples / (sigma * sigma);
  Matrix6d H = scale * (1.0 - share) / ws * Hs;
  Vector6d g = scale * (1.0 - share) / ws * gs;
  if (share > 0) {
    H += scale * share / wf * Hf;
    g += scale * share / wf * gf;
  }
  // A motion the pair leaves free (Eq. D1) stays free: Lambda' = Lambda - (Lambda m)(Lambda m)^T / m^T Lambda m,
  // with m moved to this centre (v' = v + w x (c' - c)).
  if (pair.free_motion.squaredNorm() > 0) {
    Vector6d m = pair.free_motion;
    m.tail<3>() += m.head<3>().cross(centre - pair.free_centre);
    const Vector6d hm = H * m;
    const double mhm = m.dot(hm);
    if (mhm > 0) {
      g -= hm * (m.dot(g) / mhm);
      H -= hm * hm.transpose() / mhm;
    }
  }
  // The step -H^+ g on the motions the pair fixes (eigenvalues above a millionth of the largest).
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (H + H.transpose()));
  const double largest = eig.eigenvalues().maxCoeff();
  if (!(largest > 0)) return false;
  Vector6d xi = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const double lambda = eig.eigenvalues()(k);
    if (lambda > 1e-6 * largest) xi -= eig.eigenvectors().col(k) * (eig.eigenvectors().col(k).dot(g) / lambda);
  }
  const Eigen::Vector3d omega = xi.head<3>();
  Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
  if (omega.norm() > 0)
    step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
  step.topRightCorner<3, 1>() = centre + xi.tail<3>() - step.topLeftCorner<3, 3>() * centre;
  edge = PoseGraphEdge();
  edge.source = pair.source;
  edge.target = pair.target;
  edge.transform = step * X;
  edge.centre = centre;
  edge.information = H;
  return true;
}

void MultiViewRefinement::compute(std::vector<Eigen::Matrix4d>& poses, const std::vector<char>& active, int fixed,
                                  PoseGraphTurntable* turntable, MultiViewRefinementResult& result) const {
  const auto t0 = std::chrono::steady_clock::now();
  result = MultiViewRefinementResult();
  const MultiViewRefinementParameters& p = parameters_;
  const int n = static_cast<int>(poses.size());
  if (static_cast<int>(active.size()) != n || static_cast<int>(clouds_.size()) != n)
    throw std::invalid_argument("MultiViewRefinement: poses, active flags and views differ in number");
  auto finish = [&](const std::string& status) {
    result.status = status;
    result.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<const MultiViewPair*> pairs;
  for (const MultiViewPair& pair : pairs_)
    if (pair.source >= 0 && pair.source < n && pair.target >= 0 && pair.target < n && pair.source != pair.target &&
        active[pair.source] && active[pair.target] && clouds_[pair.source] && clouds_[pair.target])
      pairs.push_back(&pair);
  result.pairs = static_cast<int>(pairs.size());
  if (fixed < 0 || fixed >= n || !active[fixed]) return finish("no fixed view: poses left as they were");
  if (pairs.empty()) return finish("no pairs of views to refine from: poses left as they were");

  // The object centre (translation changes are measured there): the mean of the active views' centroids.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (!active[i] || !clouds_[i] || clouds_[i]->empty()) continue;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const ViewPoint& q : clouds_[i]->points) c += q.getVector3fMap().cast<double>();
    centre += (poses[i] * (c / static_cast<double>(clouds_[i]->size())).homogeneous()).head<3>();
    ++count;
  }
  if (count) centre /= count;

  const std::vector<Eigen::Matrix4d> input = poses;
  const PoseGraphTurntable turntable_input = turntable ? *turntable : PoseGraphTurntable();
  const bool use_turntable = turntable && turntable->enabled;
  PoseGraphParameters graph = p.graph;
  graph.loss = p.loss;
  const PoseGraphOptimizer optimizer(graph);
  PoseGraphSummary summary;
  for (int round = 1; round <= p.max_rounds; ++round) {
    std::vector<PoseGraphEdge> found(pairs.size());
    std::vector<char> ok(pairs.size(), 0);
#pragma omp parallel for schedule(dynamic)
    for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
      const MultiViewPair& pair = *pairs[k];
      ok[k] = pairEdge(pair, poses[pair.target].inverse() * poses[pair.source], found[k]) ? 1 : 0;
    }
    std::vector<PoseGraphEdge> edges;
    for (size_t k = 0; k < pairs.size(); ++k)
      if (ok[k]) edges.push_back(found[k]);
    result.pairs_used = static_cast<int>(edges.size());
    if (edges.empty()) break;
    const std::vector<Eigen::Matrix4d> before = poses;
    optimizer.optimize(poses, active, edges, fixed, use_turntable ? turntable : nullptr, summary);
    if (!summary.solved) break;
    double largest_deg = 0.0, largest_m = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!active[i]) continue;
      largest_deg = std::max(largest_deg, rotationDeg(before[i].inverse() * poses[i]));
      largest_m = std::max(
          largest_m, (poses[i] * before[i].inverse() * centre.homogeneous() - centre.homogeneous()).head<3>().norm());
    }
    result.rounds = round;
    result.round_max_deg.push_back(largest_deg);
    if (largest_deg < p.rotation_tolerance_deg && largest_m < p.translation_tolerance) {
      result.converged = true;
      break;
    }
  }
  std::vector<double> change;
  for (int i = 0; i < n; ++i)
    if (active[i]) change.push_back(rotationDeg(input[i].inverse() * poses[i]));
  if (!change.empty()) {
    result.max_change_deg = *std::max_element(change.begin(), change.end());
    std::nth_element(change.begin(), change.begin() + change.size() / 2, change.end());
    result.median_change_deg = change[change.size() / 2];
  }
  std::ostringstream status;
  if (result.rounds == 0) {
    poses = input;
    if (turntable) *turntable = turntable_input;
    status << "no round solved (" << result.pairs_used << " of " << result.pairs << " pairs with enough correspondences"
           << (summary.message.empty() ? "" : "; " + summary.message) << "): poses left as they were";
    return finish(status.str());
  }
  if (result.max_change_deg > p.max_change_deg) {
    status << "the refinement moved a view by " << result.max_change_deg << " deg (max " << p.max_change_deg
           << "): out of the graph's basin; poses left as they were";
    poses = input;
    if (turntable) *turntable = turntable_input;
    return finish(status.str());
  }
  result.refined = true;
  status << "ok: " << result.pairs_used << " of " << result.pairs << " pairs, " << result.rounds << " rounds"
         << (result.converged ? "" : " (not converged)") << ", views moved by median " << result.median_change_deg
         << " deg, max " << result.max_change_deg << " deg";
  finish(status.str());
}

}  // namespace kinect3d
