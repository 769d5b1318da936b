#include "kinect3d_modeling/model_evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <pcl/common/transforms.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <Eigen/Eigenvalues>

#include "kinect3d_capture/error.h"
#include "kinect3d_registration/fpfh_registration.h"
#include "kinect3d_registration/nearest_neighbour_search.h"
#include "kinect3d_registration/sift_icp.h"

namespace kinect3d {
namespace {

// Area-uniform samples of the mesh surface (at least one per triangle corner set), then the vertices. With
// `normals`, each sample's unit normal: its triangle's (counter-clockwise seen from outside), a vertex the
// area-weighted sum of its triangles'.
pcl::PointCloud<pcl::PointXYZ>::Ptr sampleSurface(const TriangleMesh& mesh, double density, std::mt19937& rng,
                                                  std::vector<Eigen::Vector3f>* normals = nullptr) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  std::vector<Eigen::Vector3f> vertex_normals(normals ? mesh.vertices.size() : 0, Eigen::Vector3f::Zero());
  if (normals) normals->clear();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3f cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    const double expected = area * density;
    int n = static_cast<int>(expected);
    if (uniform(rng) < expected - n) ++n;
    for (int i = 0; i < n; ++i) {
      float u = uniform(rng), v = uniform(rng);
      if (u + v > 1.f) u = 1.f - u, v = 1.f - v;
      const Eigen::Vector3f p = a + u * (b - a) + v * (c - a);
      cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      if (normals) normals->push_back(cross.norm() > 0 ? Eigen::Vector3f(cross.normalized()) : Eigen::Vector3f::Zero());
    }
    if (normals)
      for (int k = 0; k < 3; ++k) vertex_normals[t[k]] += cross;  // |cross| = 2 x area
  }
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    cloud->push_back(pcl::PointXYZ(v.x(), v.y(), v.z()));
    if (normals)
      normals->push_back(vertex_normals[i].norm() > 0 ? Eigen::Vector3f(vertex_normals[i].normalized())
                                                      : Eigen::Vector3f::Zero());
  }
  return cloud;
}

using XyzCloud = pcl::PointCloud<pcl::PointXYZ>;

// The points as a ViewCloud (x, y, z only), the cloud type NearestNeighbourSearch takes.
ViewCloud asViewCloud(const XyzCloud& points) {
  ViewCloud out;
  out.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i].getVector3fMap() = points[i].getVector3fMap();
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

/// Points with normals facing away from the centroid (both clouds the same way, so FPFH and the
/// point-to-plane ICP see consistent signs), downsampled to `voxel` (0 keeps every point).
ViewCloud::Ptr withOutwardNormals(const XyzCloud& points, float voxel, float normal_radius) {
  XyzCloud down;
  if (voxel > 0) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(pcl::make_shared<XyzCloud>(points));
    grid.setLeafSize(voxel, voxel, voxel);
    grid.filter(down);
  } else {
    down = points;
  }
  auto cloud = pcl::make_shared<ViewCloud>();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const auto& p : down) {
    ViewPoint q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    cloud->push_back(q);
    centroid += p.getVector3fMap();
  }
  centroid /= static_cast<float>(std::max<size_t>(1, down.size()));
  estimateNormals(*cloud, normal_radius, 5, centroid);  // towards the centroid ...
  for (ViewPoint& p : *cloud) p.normal_x = -p.normal_x, p.normal_y = -p.normal_y, p.normal_z = -p.normal_z;
  return cloud;  // ... then turned outwards
}

/// RANSAC (FPFH) + point-to-plane ICP of `model` onto `reference`; returns false when RANSAC finds no pose.
bool alignModel(const XyzCloud& model, const XyzCloud& reference, float voxel, unsigned seed,
                Eigen::Matrix4d* transform, double* fitness) {
  const auto model_coarse = withOutwardNormals(model, voxel, 2.f * voxel);
  const auto reference_coarse = withOutwardNormals(reference, voxel, 2.f * voxel);
  FpfhRegistrationParameters fpfh;
  fpfh.voxel_size = voxel;
  fpfh.feature_radius = 5.f * voxel;
  fpfh.max_correspondence_distance = 1.5f * voxel;
  fpfh.max_iterations = 5000;
  fpfh.inlier_fraction = 0.4f;  // a partial model still overlaps the reference by far more
  fpfh.seed = seed;
  FpfhRegistrationResult coarse;
  FpfhRegistration(fpfh).compute(*model_coarse, *reference_coarse, coarse);
  if (!coarse.success) return false;

  // Fine: the project's ICP without SIFT pairs, run to a tight convergence (what the evaluation measures must
  // not be the alignment's error), on the points themselves (voxel centroids would move with the sampling)
  // unless a cloud is too large for that, then on a fifth of the coarse voxel.
  const float fine_voxel = voxel / 5.f;
  const size_t raw_limit = 200000;
  const auto model_fine = withOutwardNormals(model, model.size() > raw_limit ? fine_voxel : 0.f, 0.5f * voxel);
  const auto reference_fine =
      withOutwardNormals(reference, reference.size() > raw_limit ? fine_voxel / 2.f : 0.f, 0.5f * voxel);
  SiftIcpParameters icp;
  icp.use_feature_term = false;
  icp.metric = IcpMetric::kPointToPlane;
  icp.max_iterations = 60;
  icp.max_source_points = 6000;
  icp.rotation_epsilon = 1e-7;
  icp.translation_epsilon = 1e-8;
  icp.fitness_distance = 2.0 * fine_voxel;
  SiftIcp fine(icp);
  fine.setInputSource(model_fine);
  fine.setInputTarget(reference_fine);
  SiftIcpResult result;
  fine.compute(coarse.transform, result);
  *transform = result.transform;
  *fitness = result.fitness;
  return true;
}

}  // namespace

std::vector<Eigen::Vector3f> sampleMeshSurface(const TriangleMesh& mesh, double density, unsigned seed) {
  std::mt19937 rng(seed);
  const auto cloud = sampleSurface(mesh, density, rng);
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud->size());
  for (const auto& p : *cloud) points.push_back(p.getVector3fMap());
  return points;
}

double meanPointSpacing(const TriangleMesh& mesh) {
  if (mesh.vertices.size() < 2) return 0.0;
  ViewCloud cloud;
  cloud.resize(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) cloud[i].getVector3fMap() = mesh.vertices[i];
  const NearestNeighbourSearch tree(cloud);  // the point itself and its nearest neighbour: k = 2
  std::vector<int> index;
  std::vector<float> sq;
  double sum = 0;
  size_t n = 0;
  for (const Eigen::Vector3f& p : mesh.vertices) {
    if (tree.nearestK(p, 2, index, sq) < 2) continue;
    sum += std::sqrt(sq[1]);
    ++n;
  }
  return n ? sum / n : 0.0;
}

void ModelEvaluator::compute(const ViewCloud& model_in, const TriangleMesh& reference, ModelEvaluation& result) const {
  if (model_in.empty()) throw InputError("model evaluation: the model has no points");
  if (reference.vertices.empty()) throw InputError("model evaluation: the reference has no points");
  std::mt19937 rng(parameters_.seed);
  std::vector<Eigen::Vector3f> surface_normals;  // per sample of `surface`; empty for a point reference
  const auto surface = reference.triangles.empty() ? [&] {
    auto c = pcl::make_shared<XyzCloud>();
    for (const Eigen::Vector3f& v : reference.vertices) c->push_back(pcl::PointXYZ(v.x(), v.y(), v.z()));
    return c;
  }()
                                                   : sampleSurface(reference, parameters_.reference_density, rng,
                                                                   &surface_normals);
  const NearestNeighbourSearch reference_tree(asViewCloud(*surface));

  result = ModelEvaluation();
  XyzCloud model_xyz_raw;
  std::vector<size_t> finite_index;  // model_in's index of each point of model_xyz_raw
  for (size_t i = 0; i < model_in.size(); ++i) {
    const ViewPoint& p = model_in[i];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      model_xyz_raw.push_back(pcl::PointXYZ(p.x, p.y, p.z));
      finite_index.push_back(i);
    }
  }
  if (model_xyz_raw.empty()) throw InputError("model evaluation: the model has no finite points");
  result.model_points = model_xyz_raw.size();
  result.reference_points = surface->size();
  result.sampled = std::min(model_xyz_raw.size(), surface->size());  // eq. 3.6

  const int repetitions = std::max(1, parameters_.repetitions);
  float voxel = parameters_.align_voxel;
  if (parameters_.align && !(voxel > 0)) {
    Eigen::Vector3f lo, hi;
    reference.bounds(&lo, &hi);
    voxel = std::max(1e-4f, (hi - lo).norm() / 40.f);
  }
  std::vector<Eigen::Matrix4d> transforms(repetitions, Eigen::Matrix4d::Identity());
  if (parameters_.align) {
    // The reference as points for the alignment: its vertices and surface samples.
    for (int r = 0; r < repetitions; ++r) {
      double fitness = 0;
      if (alignModel(model_xyz_raw, *surface, voxel, parameters_.seed + 7919u * r, &transforms[r], &fitness)) {
        ++result.aligned_trials;
        if (r == 0) result.alignment_fitness = fitness;
      }
    }
    result.aligned = result.aligned_trials == repetitions;
    result.alignment = transforms[0];
    result.status = result.aligned ? "aligned (RANSAC + ICP) in every trial"
                                   : std::to_string(repetitions - result.aligned_trials) + " of " +
                                         std::to_string(repetitions) + " trials found no RANSAC pose (identity kept)";
  }

  const int threads = std::max(1, parameters_.threads);
  // Squared distance of each of `points` (indexed by `order`, first n) to its nearest point of `tree`, on
  // `threads` threads, each result in its own slot.
  // The project's NearestNeighbourSearch (the tree pcl::KdTreeFLANN builds, searched without its per-query
  // allocations and the OpenMP region FLANN's knnSearch opens inside this loop); queries are const.
  auto nearest = [threads](const NearestNeighbourSearch& tree, const XyzCloud& points, const size_t* order, size_t n,
                           std::vector<float>& out) {
    out.assign(n, 0.f);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int64_t i = 0; i < static_cast<int64_t>(n); ++i) {
      int index = -1;
      float sq = 0.f;
      if (tree.nearest(points[order ? order[i] : static_cast<size_t>(i)].getVector3fMap(), index, sq)) out[i] = sq;
    }
  };
  std::vector<float> sq;
  std::vector<double> all_distances;
  std::vector<size_t> order(model_xyz_raw.size());
  std::iota(order.begin(), order.end(), 0);
  XyzCloud moved;
  for (int r = 0; r < repetitions; ++r) {
    pcl::transformPointCloud(model_xyz_raw, moved, transforms[r].cast<float>());
    std::shuffle(order.begin(), order.end(), rng);
    nearest(reference_tree, moved, order.data(), result.sampled, sq);
    double sum_sq = 0;
    for (size_t i = 0; i < result.sampled; ++i) sum_sq += sq[i];
    result.trial_rmse_mm.push_back(1000.0 * std::sqrt(sum_sq / result.sampled));  // eq. 3.7
  }
  for (double t : result.trial_rmse_mm) result.rmse_mm += t / repetitions;
  for (double t : result.trial_rmse_mm) result.rmse_std_mm += (t - result.rmse_mm) * (t - result.rmse_mm);
  result.rmse_std_mm = std::sqrt(result.rmse_std_mm / repetitions);

  // Distances both ways with the first trial's pose.
  pcl::transformPointCloud(model_xyz_raw, moved, transforms[0].cast<float>());
  nearest(reference_tree, moved, nullptr, moved.size(), sq);
  all_distances.reserve(moved.size());
  for (float d : sq) all_distances.push_back(std::sqrt(d));
  std::sort(all_distances.begin(), all_distances.end());
  result.mean_mm = 1000.0 * std::accumulate(all_distances.begin(), all_distances.end(), 0.0) / all_distances.size();
  result.median_mm = 1000.0 * all_distances[all_distances.size() / 2];
  result.accuracy_mm = result.median_mm;
  result.p95_mm = 1000.0 * all_distances[std::min(all_distances.size() - 1, all_distances.size() * 95 / 100)];

  // Signed error along the reference's normal: (p - s) . n of each model point p and its nearest reference
  // sample s, n the normal of s's triangle, turned to agree with the model point's normal where the model has
  // one (so a reference with inconsistently wound triangles reads the same; a model's normals face the cameras,
  // out of the object). Positive = outside the surface. The nearest sample lies beside the foot of the
  // perpendicular, not on it, so the unsigned distance carries the sampling's floor (~0.18 mm rms) while this
  // projection does not (the tangential offset is dropped).
  if (!surface_normals.empty()) {
    std::vector<double> signed_distances(moved.size(), 0.0);
    std::vector<uint8_t> has(moved.size(), 0);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int64_t i = 0; i < static_cast<int64_t>(moved.size()); ++i) {
      int index = -1;
      float d2 = 0.f;
      const Eigen::Vector3f p = moved[i].getVector3fMap();
      if (!reference_tree.nearest(p, index, d2) || index < 0) continue;
      Eigen::Vector3f n = surface_normals[index];
      if (!(n.squaredNorm() > 0)) continue;
      const Eigen::Vector3f model_normal =
          transforms[0].topLeftCorner<3, 3>().cast<float>() * model_in[finite_index[i]].getNormalVector3fMap();
      if (model_normal.allFinite() && model_normal.dot(n) < 0) n = -n;
      signed_distances[i] = (p - (*surface)[index].getVector3fMap()).dot(n);
      has[i] = 1;
    }
    std::vector<double> s;
    s.reserve(moved.size());
    for (size_t i = 0; i < moved.size(); ++i)
      if (has[i]) s.push_back(signed_distances[i]);
    if (!s.empty()) {
      double sum = 0, sum_sq = 0;
      for (double d : s) sum += d, sum_sq += d * d;
      result.signed_mean_mm = 1000.0 * sum / s.size();
      result.signed_rms_mm = 1000.0 * std::sqrt(sum_sq / s.size());
      result.signed_median_mm = 1000.0 * median(s);
    }
  }

  // Completeness: how much of the reference the model covers (reference samples -> model).
  const NearestNeighbourSearch model_tree(asViewCloud(moved));
  const float limit = static_cast<float>(parameters_.completeness_distance * parameters_.completeness_distance);
  size_t covered = 0;
  std::vector<double> back;
  const size_t step = std::max<size_t>(1, surface->size() / 20000);
  std::vector<size_t> every_step;
  for (size_t i = 0; i < surface->size(); i += step) every_step.push_back(i);
  nearest(model_tree, *surface, every_step.data(), every_step.size(), sq);
  for (float d : sq) {
    covered += d <= limit;
    back.push_back(std::sqrt(d));
  }
  result.completeness = back.empty() ? 0.0 : static_cast<double>(covered) / back.size();
  result.completeness_median_mm = 1000.0 * median(back);
  for (double tau : parameters_.fscore_thresholds) {
    FScore f;
    f.threshold_mm = 1000.0 * tau;
    f.precision =
        static_cast<double>(std::upper_bound(all_distances.begin(), all_distances.end(), tau) - all_distances.begin()) /
        all_distances.size();
    f.recall = back.empty()
                   ? 0.0
                   : static_cast<double>(std::count_if(back.begin(), back.end(), [&](double d) { return d <= tau; })) /
                         back.size();
    f.fscore = f.precision + f.recall > 0 ? 2 * f.precision * f.recall / (f.precision + f.recall) : 0.0;
    result.fscores.push_back(f);
  }
}

PlaneFlatness planeFlatness(const ViewCloud& model, const TriangleMesh& reference, const PlaneFlatnessParameters& P) {
  if (model.empty()) throw InputError("plane flatness: the model has no points");
  if (reference.vertices.empty() || reference.triangles.empty())
    throw InputError("plane flatness: the reference has no surface (triangles)");
  std::mt19937 rng(P.seed);
  const XyzCloud::Ptr samples = sampleSurface(reference, P.reference_density, rng);
  const int n = static_cast<int>(samples->size());
  // Faces, one RANSAC plane after another on the samples not yet taken.
  std::vector<int> label(n, -1);
  std::vector<int> left(n);
  std::iota(left.begin(), left.end(), 0);
  PlaneFlatness out;
  while (static_cast<int>(out.faces.size()) < P.max_faces &&
         left.size() >= std::max<size_t>(3, static_cast<size_t>(P.min_face_fraction * n))) {
    // RANSAC on at most 8000 of the samples left (fast), the face's inliers then among all of them.
    std::vector<int> subset;
    const size_t stride = std::max<size_t>(1, left.size() / 8000);
    for (size_t i = 0; i < left.size(); i += stride) subset.push_back(left[i]);
    auto plane_model = pcl::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(samples, subset);
    pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(plane_model, P.ransac_distance);
    ransac.setMaxIterations(1000);
    if (!ransac.computeModel()) break;
    Eigen::VectorXf coefficients;
    ransac.getModelCoefficients(coefficients);
    const Eigen::Vector4f plane = coefficients / coefficients.head<3>().norm();
    std::vector<int> inliers;
    for (int i : left)
      if (std::abs(plane.head<3>().dot((*samples)[i].getVector3fMap()) + plane[3]) <= P.ransac_distance)
        inliers.push_back(i);
    if (inliers.size() < P.min_face_fraction * n) break;
    FaceFlatness face;
    face.plane = plane.cast<double>();
    face.area_m2 = inliers.size() / P.reference_density;
    for (int i : inliers) label[i] = static_cast<int>(out.faces.size());
    out.faces.push_back(face);
    std::vector<int> rest;
    for (int i : left)
      if (label[i] < 0) rest.push_back(i);
    left.swap(rest);
  }
  if (out.faces.empty()) return out;
  // Interior samples: no sample of another face (or of no face) within edge_margin.
  const NearestNeighbourSearch tree(asViewCloud(*samples));
  std::vector<uint8_t> interior(n, 0);
  {
    const double margin = static_cast<float>(P.edge_margin);  // squared as pcl::KdTreeFLANN::radiusSearch does
    std::vector<int> k;
    for (int i = 0; i < n; ++i) {
      if (label[i] < 0) continue;
      tree.withinRadius((*samples)[i].getVector3fMap(), static_cast<float>(margin * margin), k);
      interior[i] = std::all_of(k.begin(), k.end(), [&](int j) { return label[j] == label[i]; });
    }
  }
  // Model points per face.
  std::vector<std::vector<Eigen::Vector3d>> points(out.faces.size());
  for (const ViewPoint& q : model) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
    int nearest = -1;
    float d = 0.f;
    if (!tree.nearest(q.getVector3fMap(), nearest, d) || !interior[nearest]) continue;
    const int f = label[nearest];
    const Eigen::Vector3d x(q.x, q.y, q.z);
    if (std::abs(out.faces[f].plane.head<3>().dot(x) + out.faces[f].plane[3]) > P.band) continue;
    points[f].push_back(x);
  }
  double sum_fit = 0, sum_ref = 0;
  for (size_t f = 0; f < out.faces.size(); ++f) {
    FaceFlatness& face = out.faces[f];
    face.model_points = points[f].size();
    if (face.model_points < P.min_points) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : points[f]) mean += x;
    mean /= static_cast<double>(points[f].size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& x : points[f]) cov += (x - mean) * (x - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d normal = eig.eigenvectors().col(0);  // smallest eigenvalue: the fitted plane's normal
    double fit = 0, ref = 0;
    for (const auto& x : points[f]) {
      fit += std::pow(normal.dot(x - mean), 2);
      ref += std::pow(face.plane.head<3>().dot(x) + face.plane[3], 2);
    }
    sum_fit += fit, sum_ref += ref;
    out.model_points += face.model_points;
    face.rms_mm = 1000.0 * std::sqrt(fit / face.model_points);
    face.rms_to_reference_mm = 1000.0 * std::sqrt(ref / face.model_points);
  }
  if (out.model_points > 0) {
    out.rms_mm = 1000.0 * std::sqrt(sum_fit / out.model_points);
    out.rms_to_reference_mm = 1000.0 * std::sqrt(sum_ref / out.model_points);
  }
  return out;
}

}  // namespace kinect3d
