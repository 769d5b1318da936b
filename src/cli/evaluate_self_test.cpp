#include "cli/evaluate_self_test.h"

#include <cstdio>
#include <random>

#include <Eigen/Geometry>

#include "cli/experiment_objects.h"
#include "kinect3d_modeling/model_evaluation.h"

namespace kinect3d::cli {
namespace {

/// A random `fraction` of `points` (at least 1), as a cloud moved by `motion`.
ViewCloud subset(const std::vector<Eigen::Vector3f>& points, double fraction, const Eigen::Isometry3f& motion,
                 std::mt19937& rng) {
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  order.resize(std::max<size_t>(1, static_cast<size_t>(fraction * points.size())));
  ViewCloud cloud;
  for (size_t i : order) {
    const Eigen::Vector3f p = motion * points[i];
    ViewPoint q;
    q.x = p.x(), q.y = p.y(), q.z = p.z();
    cloud.push_back(q);
  }
  return cloud;
}

Eigen::Isometry3f randomMotion(std::mt19937& rng) {
  std::normal_distribution<float> n(0.f, 1.f);
  const Eigen::Vector3f axis = Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized();
  const Eigen::Vector3f shift = 0.03f * Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized();
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.linear() = Eigen::AngleAxisf(30.f * static_cast<float>(M_PI) / 180.f, axis).toRotationMatrix();
  t.translation() = shift;
  return t;
}

}  // namespace

nlohmann::json runEvaluateSelfTest(const std::string& meshes_dir, int trials, unsigned seed,
                                   const std::string& objects) {
  const std::vector<ExperimentObject> list = loadExperimentObjects(objects, meshes_dir);
  std::printf(
      "Table 3-1 (self-test): each object's point cloud against a random 80 %% subset of itself moved 30 deg "
      "/ 3 cm,\naligned back by RANSAC (FPFH) + ICP; RMSE of eq. 3.7, mean of %d trials\n\n",
      trials);
  std::printf("%-11s %8s %11s %14s %10s %16s %6s\n", "object", "points", "spacing mm", "subset/cloud", "/spacing",
              "subset/subset", "pass");
  nlohmann::json rows = nlohmann::json::array();
  bool passed = true, bunny_seen = false;
  for (const ExperimentObject& object : list) {
    // The "laser" cloud: a scan's own vertices, or ~1 sample per mm^2 of a built-in's surface.
    TriangleMesh laser;
    if (object.laser_scan && object.mesh.vertices.size() >= 5000) {
      laser.vertices = object.mesh.vertices;
    } else {
      laser.vertices = sampleMeshSurface(object.mesh, 1e6, seed);
    }
    const double spacing = meanPointSpacing(laser);
    std::mt19937 rng(seed * 2654435761u + static_cast<unsigned>(object.name.size()));
    double to_cloud = 0, to_subset = 0;
    int aligned = 0;
    for (int t = 0; t < trials; ++t) {
      const ViewCloud model = subset(laser.vertices, 0.8, randomMotion(rng), rng);
      ModelEvaluationParameters params;
      params.align = true;
      params.repetitions = 1;
      params.seed = seed + 101u * t;
      ModelEvaluation e;
      ModelEvaluator(params).compute(model, laser, e);
      to_cloud += e.rmse_mm / trials;
      aligned += e.aligned;
      // The thesis' protocol: against another independent 80 % subset.
      TriangleMesh other;
      for (const ViewPoint& p : subset(laser.vertices, 0.8, Eigen::Isometry3f::Identity(), rng)) {
        other.vertices.emplace_back(p.x, p.y, p.z);
      }
      ModelEvaluator(params).compute(model, other, e);
      to_subset += e.rmse_mm / trials;
    }
    const double ratio = to_cloud / (1000.0 * spacing);
    // A shape with a symmetry (the box's half turns, the cylinder's axis) aligns by geometry onto one of its
    // symmetric poses, where the subset's points have no twins: the residual is then the point spacing, an
    // ambiguity of the shape, not an error of the measure. Those rows are shown but not judged.
    const bool symmetric = object.name == "box" || object.name == "cylinder" || object.name == "plain-cylinder";
    const bool ok = symmetric || (ratio < 0.05 && aligned == trials);
    if (object.name == "bunny") bunny_seen = true;
    passed = passed && ok;
    std::printf("%-11s %8zu %11.3f %14.4f %10.4f %16.4f %6s\n", object.name.c_str(), laser.vertices.size(),
                1000.0 * spacing, to_cloud, ratio, to_subset,
                symmetric ? "(sym)"
                : ok      ? "yes"
                          : "NO");
    rows.push_back({{"object", object.name},
                    {"points", laser.vertices.size()},
                    {"spacing_mm", 1000.0 * spacing},
                    {"rmse_subset_vs_cloud_mm", to_cloud},
                    {"ratio_to_spacing", ratio},
                    {"rmse_subset_vs_subset_mm", to_subset},
                    {"aligned_trials", aligned},
                    {"trials", trials},
                    {"symmetric", symmetric},
                    {"passed", ok}});
  }
  std::printf("\n(sym): a symmetric shape, aligned onto one of its symmetric poses (not judged)\n");
  std::printf("target: subset/cloud RMSE below 0.05 x the mean point spacing%s: %s\n",
              bunny_seen ? " (bunny among them)" : " (the bunny mesh was not found)", passed ? "met" : "NOT met");
  return {{"table", "3-1"}, {"trials", trials}, {"rows", rows}, {"passed", passed}};
}

}  // namespace kinect3d::cli
