#include "kinect3d_registration/turntable_motion.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace kinect3d {

namespace {

constexpr double kDeg = 180.0 / M_PI;

double rotationAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

// Eq. T2: the axis direction is the least eigenvector of sum (R_i - I)^T (R_i - I) over the transforms
// kept (`keep` empty = all); unsigned.
Eigen::Vector3d axisDirection(const std::vector<Eigen::Matrix4d>& transforms, const std::vector<char>& keep) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < transforms.size(); ++i) {
    if (!keep.empty() && !keep[i]) continue;
    const Eigen::Matrix3d d = transforms[i].topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity();
    m += d.transpose() * d;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  return eig.eigenvectors().col(0).normalized();
}

// Eq. T3: a point of the axis `a`, least squares over (I - A(angle_i)) p = t_i for the transforms kept,
// with the gauge row a.p = a.c.
Eigen::Vector3d axisPoint(const std::vector<Eigen::Matrix4d>& transforms, const std::vector<double>& angles,
                          const std::vector<char>& keep, const Eigen::Vector3d& a, const Eigen::Vector3d& centre) {
  Eigen::Matrix3d ata = a * a.transpose();
  Eigen::Vector3d atb = a * a.dot(centre);
  for (size_t i = 0; i < transforms.size(); ++i) {
    if (!keep.empty() && !keep[i]) continue;
    const Eigen::Matrix3d d = Eigen::Matrix3d::Identity() - Eigen::AngleAxisd(angles[i], a).toRotationMatrix();
    ata += d.transpose() * d;
    atb += d.transpose() * transforms[i].topRightCorner<3, 1>();
  }
  return ata.ldlt().solve(atb);
}

}  // namespace

Eigen::Matrix4d turntablePose(const TurntableAxis& axis, double angle) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis.direction.normalized()).toRotationMatrix();
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.topLeftCorner<3, 3>() = r;
  t.topRightCorner<3, 1>() = axis.point - r * axis.point;  // Eq. T1
  return t;
}

double twistAngle(const Eigen::Matrix4d& pose, const Eigen::Vector3d& direction) {
  const Eigen::Quaterniond q(Eigen::Matrix3d(pose.topLeftCorner<3, 3>()));
  // Swing-twist: the twist about `direction` is the quaternion's projection onto it.
  const double s = q.vec().dot(direction.normalized());
  double angle = 2.0 * std::atan2(s, q.w());
  if (angle > M_PI) angle -= 2.0 * M_PI;
  if (angle <= -M_PI) angle += 2.0 * M_PI;
  return angle;
}

void TurntableFitter::compute(const std::vector<Eigen::Matrix4d>& poses, const Eigen::Vector3d& centre,
                              TurntableFit& fit) const {
  fit = TurntableFit();
  const TurntableFitParameters& p = parameters_;
  const int n = static_cast<int>(poses.size());
  std::ostringstream why;
  if (n < p.min_views) {
    why << n << " poses (at least " << p.min_views << " are needed for a turntable axis)";
    fit.reason = why.str();
    return;
  }
  double largest_turn = 0.0;
  for (const Eigen::Matrix4d& t : poses) largest_turn = std::max(largest_turn, rotationAngle(t.topLeftCorner<3, 3>()));
  if (largest_turn * kDeg < p.min_turn_deg) {
    why << "the poses turn by " << largest_turn * kDeg << " deg at most (at least " << p.min_turn_deg
        << " are needed for a turntable axis)";
    fit.reason = why.str();
    return;
  }
  Eigen::Vector3d a = axisDirection(poses, {});  // Eq. T2

  // Angles, unwrapped along the scan; the axis signed so that the scan turns positively about it.
  auto anglesAbout = [&](const Eigen::Vector3d& dir) {
    std::vector<double> angles(n);
    for (int i = 0; i < n; ++i) {
      angles[i] = twistAngle(poses[i], dir);
      if (i > 0) {
        while (angles[i] - angles[i - 1] > M_PI) angles[i] -= 2.0 * M_PI;
        while (angles[i] - angles[i - 1] <= -M_PI) angles[i] += 2.0 * M_PI;
      }
    }
    return angles;
  };
  std::vector<double> angles = anglesAbout(a);
  if (angles.back() - angles.front() < 0) {
    a = -a;
    angles = anglesAbout(a);
  }

  fit.axis.direction = a;
  fit.axis.point = axisPoint(poses, angles, {}, a, centre);  // Eq. T3
  fit.angles = angles;
  fit.valid = true;

  double r2 = 0.0, t2 = 0.0;
  const Eigen::Vector4d c(centre.x(), centre.y(), centre.z(), 1.0);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix4d model = turntablePose(fit.axis, angles[i]);
    const double dr = rotationAngle(model.topLeftCorner<3, 3>().transpose() * poses[i].topLeftCorner<3, 3>()) * kDeg;
    const double dt = (poses[i] * c - model * c).head<3>().norm();
    r2 += dr * dr;
    t2 += dt * dt;
    fit.max_rotation_deg = std::max(fit.max_rotation_deg, dr);
    fit.max_translation = std::max(fit.max_translation, dt);
  }
  fit.rotation_rms_deg = std::sqrt(r2 / n);
  fit.translation_rms = std::sqrt(t2 / n);
  fit.is_turntable = fit.rotation_rms_deg <= p.max_rotation_rms_deg && fit.translation_rms <= p.max_translation_rms;
  why << n << " poses turning " << (angles.back() - angles.front()) * kDeg << " deg fit one axis to "
      << fit.rotation_rms_deg << " deg, " << fit.translation_rms * 1000 << " mm RMS (max " << p.max_rotation_rms_deg
      << " deg, " << p.max_translation_rms * 1000 << " mm)";
  if (!fit.is_turntable && n >= 3) {
    // Eq. T4: the steps between consecutive poses, fitted robustly.
    const int m = n - 1;
    std::vector<Eigen::Matrix4d> step(m);
    for (int k = 0; k < m; ++k) step[k] = poses[k].inverse() * poses[k + 1];
    std::vector<char> inlier(m, 1);
    TurntableAxis line;
    std::vector<double> rot(m), trans(m);
    for (int round = 0; round < 5; ++round) {
      Eigen::Vector3d as = axisDirection(step, inlier);
      if (as.dot(a) < 0) as = -as;  // signed as the poses' axis
      std::vector<double> phi(m);
      for (int k = 0; k < m; ++k) phi[k] = twistAngle(step[k], as);
      line.direction = as;
      line.point = axisPoint(step, phi, inlier, as, centre);
      std::vector<char> next(m, 0);
      int count = 0;
      for (int k = 0; k < m; ++k) {
        const Eigen::Matrix4d model = turntablePose(line, phi[k]);
        rot[k] = rotationAngle(model.topLeftCorner<3, 3>().transpose() * step[k].topLeftCorner<3, 3>()) * kDeg;
        trans[k] = (step[k] * c - model * c).head<3>().norm();
        next[k] = rot[k] <= p.step_outlier_deg && trans[k] <= p.step_outlier_translation;
        count += next[k];
      }
      const bool settled = next == inlier;
      inlier = next;
      if (count < 2 || settled) break;
    }
    double sr2 = 0.0, st2 = 0.0;
    int count = 0;
    for (int k = 0; k < m; ++k) {
      if (!inlier[k]) continue;
      sr2 += rot[k] * rot[k];
      st2 += trans[k] * trans[k];
      ++count;
    }
    fit.steps = m;
    fit.inlier_steps = count;
    fit.step_rotation_rms_deg = count > 0 ? std::sqrt(sr2 / count) : 0.0;
    fit.step_translation_rms = count > 0 ? std::sqrt(st2 / count) : 0.0;
    // The line in the object frame (the steps' is the first pose's frame).
    TurntableAxis object_line;
    object_line.direction = (poses[0].topLeftCorner<3, 3>() * line.direction).normalized();
    object_line.point = (poses[0] * line.point.homogeneous()).head<3>();
    // The poses re-chained with each outlier step replaced by the line's turn: a turntable's then fit the
    // line as poses (Eqs. T2-T3's bounds); a camera that wanders a little at every step does not.
    double cr2 = 0.0, ct2 = 0.0;
    Eigen::Matrix4d chained = poses[0];
    for (int k = 0; k <= m; ++k) {
      if (k > 0)
        chained =
            chained * (inlier[k - 1] ? step[k - 1] : turntablePose(line, twistAngle(step[k - 1], line.direction)));
      const Eigen::Matrix4d model = turntablePose(object_line, twistAngle(chained, object_line.direction));
      const double dr = rotationAngle(model.topLeftCorner<3, 3>().transpose() * chained.topLeftCorner<3, 3>()) * kDeg;
      const double dt = (chained * c - model * c).head<3>().norm();
      cr2 += dr * dr;
      ct2 += dt * dt;
    }
    const double chained_rotation_rms = std::sqrt(cr2 / n), chained_translation_rms = std::sqrt(ct2 / n);
    // The steps' own noise adds up over the scan as a random walk (sqrt(m) times the step RMS); a
    // camera that wanders the same way at every step adds up linearly, m times.
    const double walk = std::sqrt(static_cast<double>(m));
    const double max_chained_rotation = std::max(p.max_rotation_rms_deg, walk * fit.step_rotation_rms_deg);
    const double max_chained_translation = std::max(p.max_translation_rms, walk * fit.step_translation_rms);
    const bool robust = count >= 2 && count >= p.min_step_inlier_fraction * m &&
                        fit.step_rotation_rms_deg <= p.max_step_rotation_rms_deg &&
                        fit.step_translation_rms <= p.max_step_translation_rms &&
                        chained_rotation_rms <= max_chained_rotation &&
                        chained_translation_rms <= max_chained_translation;
    why << (robust ? ", but " : "; ") << count << " of " << m << " steps between them turn about one line to "
        << fit.step_rotation_rms_deg << " deg, " << fit.step_translation_rms * 1000 << " mm RMS (at least "
        << p.min_step_inlier_fraction * 100 << " % within " << p.step_outlier_deg << " deg, "
        << p.step_outlier_translation * 1000 << " mm; max " << p.max_step_rotation_rms_deg << " deg, "
        << p.max_step_translation_rms * 1000 << " mm RMS), the poses re-chained over them to " << chained_rotation_rms
        << " deg, " << chained_translation_rms * 1000 << " mm RMS (max " << max_chained_rotation << " deg, "
        << max_chained_translation * 1000 << " mm: the larger of the poses' bounds and the steps' RMS times sqrt(" << m
        << "))";
    if (robust) {
      // The steps' line is the axis; the angles are the poses' twists about it.
      fit.is_turntable = true;
      fit.axis = object_line;
      fit.angles = anglesAbout(object_line.direction);
      why << ": " << m - count << " wrong step" << (m - count == 1 ? "" : "s");
    }
  }
  fit.reason = (fit.is_turntable ? "turntable: " : "not a turntable: ") + why.str();
}

bool symmetryAxis(const ViewCloud& cloud, TurntableAxis& axis, double max_ratio, double* ratio) {
  if (ratio) *ratio = 1.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const ViewPoint& pt : cloud.points) {
    if (!std::isfinite(pt.x) || !std::isfinite(pt.normal_x)) continue;
    c += pt.getVector3fMap().cast<double>();
    ++count;
  }
  if (count < 50) return false;
  c /= static_cast<double>(count);
  double rho2 = 0.0;
  for (const ViewPoint& pt : cloud.points)
    if (std::isfinite(pt.x) && std::isfinite(pt.normal_x))
      rho2 += (pt.getVector3fMap().cast<double>() - c).squaredNorm();
  const double rho = std::max(1e-3, std::sqrt(rho2 / count));
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  for (const ViewPoint& pt : cloud.points) {
    if (!std::isfinite(pt.x) || !std::isfinite(pt.normal_x)) continue;
    const Eigen::Vector3d x = pt.getVector3fMap().cast<double>(), nrm = pt.getNormalVector3fMap().cast<double>();
    Eigen::Matrix<double, 6, 1> j;
    j.head<3>() = (x - c).cross(nrm) / rho;  // rotation scaled by rho: both halves in metres
    j.tail<3>() = nrm;
    h.noalias() += j * j.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
  // The null space: the smallest eigenvalues before the first large gap (a cylinder also slides along
  // its axis, a sphere turns about any axis through its centre).
  const Eigen::Matrix<double, 6, 1> lambda = eig.eigenvalues().cwiseMax(0.0);
  // The largest d with a gap lambda_(d-1) / lambda_d below max_ratio: the null space of a cylinder is its
  // slide (exactly free) and its spin (free but for the normals' noise), both below the gap.
  int d = 0;
  double r = 1.0;
  for (int k = 1; k <= 3; ++k) {
    const double gap = lambda(k - 1) / std::max(1e-15, lambda(k));
    if (gap < max_ratio) r = gap, d = k;
    if (d == 0) r = std::min(r, gap);
  }
  if (ratio) *ratio = r;
  if (d == 0) return false;  // every motion is constrained
  // Three free motions: a plane (two slides and the spin about its normal) or a sphere (any turn): no one
  // axis the object turns about; a plane's spin taken for it places a box's views round its front face.
  if (d == 3) return false;
  // The null motion that turns most: the unit combination of the null vectors with the largest rotation.
  const Eigen::MatrixXd null = eig.eigenvectors().leftCols(d);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> turn(null.topRows(3).transpose() * null.topRows(3));
  const Eigen::Matrix<double, 6, 1> v = null * turn.eigenvectors().col(d - 1);
  // A turn about an axis at distance e from the centroid is (rho w, e w): its rotation half is small only
  // when the axis is far outside the object; a slide along a plane or an extrusion has none.
  if (v.head<3>().norm() < 0.3) return false;
  const Eigen::Vector3d w = v.head<3>() / rho, t = v.tail<3>();
  axis.direction = w.normalized();
  axis.point = c + w.cross(t) / w.squaredNorm();
  return true;
}

}  // namespace kinect3d
