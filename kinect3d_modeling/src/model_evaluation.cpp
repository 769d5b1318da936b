#include "kinect3d_modeling/model_evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <pcl/kdtree/kdtree_flann.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

// Area-uniform samples of the mesh surface (at least one per triangle corner set).
pcl::PointCloud<pcl::PointXYZ>::Ptr sampleSurface(const TriangleMesh& mesh, double density, std::mt19937& rng) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double expected = area * density;
    int n = static_cast<int>(expected);
    if (uniform(rng) < expected - n) ++n;
    for (int i = 0; i < n; ++i) {
      float u = uniform(rng), v = uniform(rng);
      if (u + v > 1.f) u = 1.f - u, v = 1.f - v;
      const Eigen::Vector3f p = a + u * (b - a) + v * (c - a);
      cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    }
  }
  for (const Eigen::Vector3f& v : mesh.vertices) cloud->push_back(pcl::PointXYZ(v.x(), v.y(), v.z()));
  return cloud;
}

}  // namespace

void ModelEvaluator::compute(const ViewCloud& model, const TriangleMesh& reference, ModelEvaluation& result) const {
  if (model.empty()) throw InputError("model evaluation: the model has no points");
  if (reference.triangles.empty()) throw InputError("model evaluation: the reference mesh has no triangles");
  std::mt19937 rng(parameters_.seed);
  const auto surface = sampleSurface(reference, parameters_.reference_density, rng);
  pcl::KdTreeFLANN<pcl::PointXYZ> reference_tree;
  reference_tree.setInputCloud(surface);

  result = ModelEvaluation();
  result.model_points = model.size();
  result.reference_points = surface->size();
  result.sampled = std::min(model.size(), surface->size());  // eq. 3.6

  std::vector<int> index(1);
  std::vector<float> sq(1);
  std::vector<double> all_distances;
  std::vector<size_t> order(model.size());
  std::iota(order.begin(), order.end(), 0);
  const int repetitions = std::max(1, parameters_.repetitions);
  for (int r = 0; r < repetitions; ++r) {
    std::shuffle(order.begin(), order.end(), rng);
    double sum_sq = 0;
    for (size_t i = 0; i < result.sampled; ++i) {
      const ViewPoint& p = model[order[i]];
      reference_tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, p.z), 1, index, sq);
      sum_sq += sq[0];
      if (r == 0) all_distances.push_back(std::sqrt(sq[0]));
    }
    result.rmse_mm += 1000.0 * std::sqrt(sum_sq / result.sampled) / repetitions;  // eq. 3.7
  }
  std::sort(all_distances.begin(), all_distances.end());
  result.mean_mm = 1000.0 * std::accumulate(all_distances.begin(), all_distances.end(), 0.0) / all_distances.size();
  result.median_mm = 1000.0 * all_distances[all_distances.size() / 2];
  result.p95_mm = 1000.0 * all_distances[std::min(all_distances.size() - 1, all_distances.size() * 95 / 100)];

  // Completeness: how much of the reference the model covers.
  auto model_xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const ViewPoint& p : model) model_xyz->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::KdTreeFLANN<pcl::PointXYZ> model_tree;
  model_tree.setInputCloud(model_xyz);
  const float limit = static_cast<float>(parameters_.completeness_distance * parameters_.completeness_distance);
  size_t covered = 0, checked = 0;
  const size_t step = std::max<size_t>(1, surface->size() / 20000);
  for (size_t i = 0; i < surface->size(); i += step, ++checked) {
    model_tree.nearestKSearch((*surface)[i], 1, index, sq);
    covered += sq[0] <= limit;
  }
  result.completeness = checked ? static_cast<double>(covered) / checked : 0.0;
}

}  // namespace kinect3d
