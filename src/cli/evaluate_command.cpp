// kinect3d evaluate --model M --reference R: the thesis' error of a model against a reference scan (3.4):
// the model aligned to the reference (RANSAC on FPFH + the project's ICP), R = min(R1, R2) sampled points,
// RMSE of eq. 3.7 averaged over --trials trials, plus accuracy / completeness medians and F-scores.
// --self-test reproduces Table 3-1: a "laser" cloud against a displaced random 80 % subset of itself.
#include <cstdio>
#include <filesystem>
#include <random>

#include <pcl/PolygonMesh.h>
#include <pcl/common/transforms.h>
#include <pcl/conversions.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/evaluate_self_test.h"
#include "cli/experiment_objects.h"
#include "cli/json_file.h"
#include "cli/plane_flatness_json.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_modeling/model_evaluation.h"

namespace fs = std::filesystem;

namespace kinect3d::cli {
namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

/// The vertices of a PLY / OBJ mesh or the points of a PLY / PCD cloud, times `scale`.
pcl::PolygonMesh loadPolygons(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": file not found");
  const std::string ext = lowerExtension(path);
  pcl::PolygonMesh mesh;
  int rc = -1;
  if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(path, mesh);
  } else if (ext == ".obj") {
    rc = pcl::io::loadOBJFile(path, mesh);
  } else if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(path, mesh.cloud);
  } else {
    throw InputError(path + ": unknown type '" + ext + "' (expected .ply, .obj or .pcd)");
  }
  if (rc < 0 || mesh.cloud.width * mesh.cloud.height == 0) throw InputError(path + ": cannot read points from it");
  return mesh;
}

ViewCloud loadModelPoints(const std::string& path, double scale) {
  const pcl::PolygonMesh mesh = loadPolygons(path);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(mesh.cloud, xyz);
  ViewCloud cloud;
  for (const auto& p : xyz) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    ViewPoint q;
    q.x = static_cast<float>(p.x * scale), q.y = static_cast<float>(p.y * scale), q.z = static_cast<float>(p.z * scale);
    cloud.push_back(q);
  }
  if (cloud.empty()) throw InputError(path + ": no finite points");
  return cloud;
}

/// A mesh reference (its surface), or a cloud (its points) when the file has no faces.
TriangleMesh loadReference(const std::string& path, double scale) {
  const pcl::PolygonMesh mesh = loadPolygons(path);
  if (!mesh.polygons.empty()) return loadMesh(path, scale);
  TriangleMesh points;
  for (const ViewPoint& p : loadModelPoints(path, scale)) points.vertices.emplace_back(p.x, p.y, p.z);
  return points;
}

nlohmann::json toJson(const ModelEvaluation& e) {
  nlohmann::json fscores = nlohmann::json::array();
  for (const FScore& f : e.fscores) {
    fscores.push_back(
        {{"threshold_mm", f.threshold_mm}, {"precision", f.precision}, {"recall", f.recall}, {"fscore", f.fscore}});
  }
  std::vector<double> alignment(e.alignment.data(), e.alignment.data() + 16);
  return {{"model_points", e.model_points},
          {"reference_points", e.reference_points},
          {"sampled", e.sampled},
          {"rmse_mm", e.rmse_mm},
          {"rmse_std_mm", e.rmse_std_mm},
          {"trial_rmse_mm", e.trial_rmse_mm},
          {"mean_mm", e.mean_mm},
          {"median_mm", e.median_mm},
          {"p95_mm", e.p95_mm},
          {"signed_mean_mm", jsonNumber(e.signed_mean_mm)},
          {"signed_median_mm", jsonNumber(e.signed_median_mm)},
          {"accuracy_mm", e.accuracy_mm},
          {"completeness_mm", e.completeness_median_mm},
          {"completeness_fraction", e.completeness},
          {"fscores", fscores},
          {"aligned", e.aligned},
          {"aligned_trials", e.aligned_trials},
          {"alignment_fitness", e.alignment_fitness},
          {"alignment_column_major", alignment},
          {"status", e.status}};
}

int runEvaluate(int argc, char** argv) {
  std::string model_path, reference_path, json_path, meshes_dir, objects = "all";
  double scale = 1.0, reference_scale = 1.0;
  bool self_test = false, align = true, planes = false;
  ModelEvaluationParameters params;
  po::options_description options("evaluate options");
  options.add_options()("model", po::value(&model_path),
                        "model to evaluate: mesh (PLY/OBJ, its vertices) or cloud (PLY/PCD)")(
      "reference", po::value(&reference_path), "reference: a mesh (its surface) or a cloud (its points)")(
      "trials", po::value(&params.repetitions)->default_value(5), "trials (RANSAC + ICP + sampling), RMSE averaged")(
      "seed", po::value(&params.seed)->default_value(1), "seed of the first trial")(
      "align", po::value(&align)->default_value(true),
      "align the model to the reference first (false: they share a frame, e.g. a simulated scan)")(
      "scale", po::value(&scale)->default_value(1.0), "model units to metres")(
      "reference-scale", po::value(&reference_scale)->default_value(1.0),
      "reference units to metres (0.001 for LINEMOD meshes in mm)")("json", po::value(&json_path),
                                                                    "also write the figures as JSON")(
      "planes", po::bool_switch(&planes),
      "also the flatness of the model's planar faces: RANSAC planes of the reference, RMS of the (aligned) model "
      "points within 3 mm of each face and 5 mm from its edges, about a plane fitted to them")(
      "self-test", po::bool_switch(&self_test), "reproduce Table 3-1 (a cloud against a displaced subset of itself)")(
      "meshes", po::value(&meshes_dir)->default_value(defaultSelfTestMeshes()),
      "--self-test: folder of the shared meshes (LINEMOD's obj_*.ply in mm are scaled); skipped when missing")(
      "objects", po::value(&objects)->default_value(objects),
      "--self-test: all, builtin, shared, or names (box, mug, cylinder, bunny, dragon, linemod01 ...)");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "evaluate --model M --reference R [--trials 5] [--seed S] [--align true|false] [--json OUT]\n"
                    "       kinect3d evaluate --self-test [--objects all] [--meshes DIR] [--trials 5] [--json OUT]",
                    options, pos, &vm)) {
    return 0;
  }
  if (params.repetitions < 1) throw InputError("--trials must be >= 1");
  if (self_test) {
    const nlohmann::json table = runEvaluateSelfTest(meshes_dir, params.repetitions, params.seed, objects);
    if (!json_path.empty()) writeJsonFile(json_path, table, "self-test table");
    return table.value("passed", false) ? 0 : 1;
  }
  if (model_path.empty() || reference_path.empty())
    throw InputError("evaluate needs --model and --reference (or --self-test)");
  if (!(scale > 0) || !(reference_scale > 0)) throw InputError("--scale and --reference-scale must be > 0");
  const ViewCloud model = loadModelPoints(model_path, scale);
  const TriangleMesh reference = loadReference(reference_path, reference_scale);
  params.align = align;
  ModelEvaluation e;
  ModelEvaluator(params).compute(model, reference, e);
  std::printf("model %s: %zu points; reference %s: %s, %zu points; R = %zu (eq. 3.6)\n", model_path.c_str(),
              e.model_points, reference_path.c_str(), reference.triangles.empty() ? "cloud" : "mesh surface",
              e.reference_points, e.sampled);
  if (align) std::printf("alignment: %s, ICP fitness %.3f\n", e.status.c_str(), e.alignment_fitness);
  std::printf("RMSE (eq. 3.7, mean of %d trials): %.4f mm (std %.4f)\n", params.repetitions, e.rmse_mm, e.rmse_std_mm);
  std::printf("accuracy (median model -> reference) %.4f mm, completeness (median reference -> model) %.4f mm\n",
              e.accuracy_mm, e.completeness_median_mm);
  for (const FScore& f : e.fscores) {
    std::printf("F-score @ %.1f mm: %.4f (precision %.4f, recall %.4f)\n", f.threshold_mm, f.fscore, f.precision,
                f.recall);
  }
  nlohmann::json planes_json;
  if (planes) {
    ViewCloud aligned;
    pcl::transformPointCloud(model, aligned, Eigen::Matrix4f(e.alignment.cast<float>()));
    const PlaneFlatness flat = planeFlatness(aligned, reference);
    for (const FaceFlatness& f : flat.faces) {
      std::printf("face n = (%+.3f %+.3f %+.3f), %.1f cm2: %zu points, RMS %.3f mm (to the reference plane %.3f mm)\n",
                  f.plane[0], f.plane[1], f.plane[2], 1e4 * f.area_m2, f.model_points, f.rms_mm, f.rms_to_reference_mm);
    }
    std::printf("plane RMS over %zu faces: %.3f mm (to the reference planes %.3f mm), %zu points\n", flat.faces.size(),
                flat.rms_mm, flat.rms_to_reference_mm, flat.model_points);
    planes_json = planeFlatnessJson(flat);
  }
  if (!json_path.empty()) {
    nlohmann::json j = toJson(e);
    if (planes) j["planes"] = planes_json;
    j["model"] = model_path;
    j["reference"] = reference_path;
    writeJsonFile(json_path, j, "evaluation");
  }
  if (align && !e.aligned) {
    std::fprintf(stderr, "warning: %s\n", e.status.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

KINECT3D_COMMAND("evaluate", "a model's error against a reference scan (thesis 3.4: RANSAC + ICP, eq. 3.7, F-score)",
                 runEvaluate);

}  // namespace kinect3d::cli
