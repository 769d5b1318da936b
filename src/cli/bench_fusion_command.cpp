// kinect3d bench fusion: the model's own error, registration left out. Simulated turntable scans (as
// `kinect3d experiment` makes them: ground-truth masks, 0.7 m for the scanned meshes, 0.8 m for the built-ins)
// go through the pipeline's per-view stages (segmentation, denoising: ReconstructionPipeline::prepare, the
// frames `reconstruct` fuses) and are fused by ModelBuilder at the ground-truth poses. Each stage's points are
// measured against the reference surface (ModelEvaluator): the fused voxels (before outlier removal and MLS),
// the model's points (after MLS) and the mesh's vertices, each with eq. 3.7's RMSE and the signed error along
// the reference's normal (mean, median: negative = inside the true surface). Prints a table, writes JSON.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <pcl/conversions.h>
#include <nlohmann/json.hpp>

#include "cli/bench.h"
#include "cli/experiment_objects.h"
#include "cli/json_file.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_modeling/model_builder.h"
#include "kinect3d_modeling/model_evaluation.h"
#include "kinect3d_modeling/reconstruction_pipeline.h"

namespace kinect3d::cli {
namespace {

struct StageError {
  size_t points = 0;
  double rmse_mm = NAN, signed_mean_mm = NAN, signed_median_mm = NAN, signed_rms_mm = NAN;
};

StageError measure(const ViewCloud& points, const TriangleMesh& reference) {
  StageError s;
  if (points.empty()) return s;
  ModelEvaluation e;
  ModelEvaluator().compute(points, reference, e);
  s.points = e.model_points;
  s.rmse_mm = e.rmse_mm;
  s.signed_mean_mm = e.signed_mean_mm;
  s.signed_median_mm = e.signed_median_mm;
  s.signed_rms_mm = e.signed_rms_mm;
  return s;
}

nlohmann::json toJson(const StageError& s) {
  return {{"points", s.points},
          {"rmse_mm", jsonNumber(s.rmse_mm)},
          {"signed_mean_mm", jsonNumber(s.signed_mean_mm)},
          {"signed_median_mm", jsonNumber(s.signed_median_mm)},
          {"signed_rms_mm", jsonNumber(s.signed_rms_mm)}};
}

int runBenchFusion(int argc, char** argv) {
  po::options_description options("bench fusion options");
  std::string objects_arg = "bunny", sensors_arg = "kinect1,kinect2", views_arg = "15,45,75", json,
              denoise = "trilateral";
  std::string meshes = defaultSelfTestMeshes();
  uint64_t seed = 1;
  ModelBuilderParameters builder;
  options.add_options()("objects", po::value(&objects_arg)->default_value(objects_arg),
                        "comma-separated: box, mug, cylinder, bunny, dragon, linemod01 ... (all, shared, builtin)")(
      "sensor", po::value(&sensors_arg)->default_value(sensors_arg), "comma-separated: kinect1, kinect2, ideal")(
      "views", po::value(&views_arg)->default_value(views_arg), "comma-separated view counts")(
      "seed", po::value(&seed)->default_value(seed), "simulator noise seed")(
      "meshes", po::value(&meshes)->default_value(meshes), "folder of the shared meshes")(
      "denoise-method", po::value(&denoise)->default_value(denoise), "the views' denoising (as reconstruct)")(
      "edge-margin", po::value(&builder.sampling.edge_margin)->default_value(builder.sampling.edge_margin),
      "sensor pixels removed at depth edges and the silhouette")(
      "mls-radius", po::value(&builder.mls_radius)->default_value(builder.mls_radius),
      "MLS radius (m); 0 = automatic, < 0 = no MLS")(
      "mls-footprints", po::value(&builder.mls_footprints)->default_value(builder.mls_footprints),
      "automatic MLS radius in sensor pixel footprints")(
      "mls-order", po::value(&builder.mls_polynomial_order)->default_value(builder.mls_polynomial_order),
      "MLS polynomial order")("voxel-footprints",
                              po::value(&builder.voxel_footprints)->default_value(builder.voxel_footprints),
                              "automatic fusion voxel in sensor pixel footprints")(
      "mls-normal-agreement", po::value(&builder.mls_normal_agreement)->default_value(builder.mls_normal_agreement),
      "weighted MLS leaves out neighbours whose normal's cosine with the query's is below this (another surface: "
      "a thin wall's other side); -1 keeps all")("mls-weighted",
                                                 po::value(&builder.mls_weighted)->default_value(builder.mls_weighted),
                                                 "weighted MLS (false: pcl::MovingLeastSquares)")(
      "min-confidence", po::value(&builder.min_confidence)->default_value(builder.min_confidence),
      "drop voxels below this fraction of the median summed weight")("json", po::value(&json),
                                                                     "write the results as JSON here");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv, "bench fusion [--objects bunny,mug] [--sensor kinect1,kinect2] [--views 15,45,75]",
                    options, pos, &vm))
    return 0;
  const std::vector<ExperimentObject> objects = loadExperimentObjects(objects_arg, meshes);
  if (objects.empty()) throw InputError("bench fusion: none of the objects '" + objects_arg + "' was found");
  std::vector<int> view_counts;
  for (const std::string& v : splitList(views_arg)) {
    const int n = std::stoi(v);
    if (n < 2) throw InputError("bench fusion: --views must be at least 2 (got " + v + ")");
    view_counts.push_back(n);
  }
  ReconstructionPipelineParameters pipeline_params;
  pipeline_params.denoiser.method = denoiseMethodFromString(denoise);
  pipeline_params.kept_frame = KeptFrame::kDenoised;

  BenchTable table({"object", "sensor", "views", "fused pts", "fused rmse", "fused mean", "fused med", "model pts",
                    "model rmse", "model mean", "model med", "mesh rmse", "mesh mean", "mesh med", "s"});
  nlohmann::json cells = nlohmann::json::array();
  std::printf(
      "Fusion at the ground-truth poses: eq. 3.7 RMSE and signed error along the reference normal (mean, median; "
      "negative = inside), mm\n");
  for (const ExperimentObject& object : objects) {
    for (const std::string& sensor_name : splitList(sensors_arg)) {
      const DepthSensorType sensor = parseDepthSensorType(sensor_name);
      for (const int views : view_counts) {
        const auto start = std::chrono::steady_clock::now();
        TurntableSimulatorParams sim;
        sim.views = views;
        sim.distance = object.laser_scan ? 0.7 : 0.8;
        sim.sensor = sensor;
        sim.up_axis = object.up_axis;
        sim.seed = seed;
        const TurntableSimulator simulator(object.mesh, sim);
        const TriangleMesh reference = simulator.referenceMesh();
        ModelBuilderParameters b = builder;
        b.sampling.noise = DepthNoiseModel::fromName(sensor == DepthSensorType::kKinect2 ? "kinect2" : "kinect1");
        ReconstructionPipeline pipeline(pipeline_params);
        std::vector<ModelViewInput> inputs;
        for (size_t i = 0; i < simulator.size(); ++i) {
          SimulatedView view = simulator.renderView(i);
          view.frame.mask = view.gt_mask;
          view.frame.view_id = static_cast<uint32_t>(i);
          PreparedView prepared;
          pipeline.prepare(view.frame, prepared);
          if (prepared.failed || !prepared.outcome.frame) continue;
          ModelViewInput in;
          in.frame = prepared.outcome.frame;
          in.pose = view.pose.matrix();
          inputs.push_back(in);
        }
        BuiltModel model;
        ModelBuilder(b).compute(inputs, model);
        ViewCloud mesh_vertices;
        pcl::fromPCLPointCloud2(model.mesh.cloud, mesh_vertices);
        const StageError fused = measure(*model.fused, reference), smoothed = measure(*model.smoothed, reference),
                         mesh = measure(mesh_vertices, reference);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        auto n3 = [](double v) { return BenchTable::number(v, 3); };
        table.add({object.name, sensor_name, std::to_string(views), std::to_string(fused.points), n3(fused.rmse_mm),
                   n3(fused.signed_mean_mm), n3(fused.signed_median_mm), std::to_string(smoothed.points),
                   n3(smoothed.rmse_mm), n3(smoothed.signed_mean_mm), n3(smoothed.signed_median_mm), n3(mesh.rmse_mm),
                   n3(mesh.signed_mean_mm), n3(mesh.signed_median_mm), BenchTable::number(seconds, 1)});
        std::printf("%s %s %d views: model RMSE %.3f mm, signed mean %.3f mm (%.1f s)\n", object.name.c_str(),
                    sensor_name.c_str(), views, smoothed.rmse_mm, smoothed.signed_mean_mm, seconds);
        std::fflush(stdout);
        cells.push_back({{"object", object.name},
                         {"sensor", sensor_name},
                         {"views", views},
                         {"fused_views", inputs.size()},
                         {"voxel_mm", 1000.0 * model.voxel},
                         {"mls_radius_mm", 1000.0 * model.mls_radius},
                         {"fused", toJson(fused)},
                         {"model", toJson(smoothed)},
                         {"mesh", toJson(mesh)},
                         {"seconds", seconds}});
      }
    }
  }
  table.print();
  if (!json.empty()) {
    writeJsonFile(json,
                  {{"benchmark", "fusion"},
                   {"seed", seed},
                   {"denoise_method", denoise},
                   {"edge_margin", builder.sampling.edge_margin},
                   {"mls_radius", builder.mls_radius},
                   {"mls_weighted", builder.mls_weighted},
                   {"mls_normal_agreement", builder.mls_normal_agreement},
                   {"min_confidence", builder.min_confidence},
                   {"cells", cells}},
                  "fusion benchmark");
    std::printf("wrote %s\n", json.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("fusion", "model error at the ground-truth poses, per stage (fused, MLS, mesh), signed", runBenchFusion);

}  // namespace kinect3d::cli
