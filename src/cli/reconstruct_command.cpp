// kinect3d reconstruct INPUT --out DIR: the whole method in one process over a views folder, TUM folder
// or bag — segmentation, denoising, super-resolution, registration, global alignment, fusion, MLS, meshing — writing
// model.ply (coloured mesh), model_cloud.ply, poses.txt and report.json, and, where the input has
// ground truth, the pose and surface errors.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli/alignment_options.h"
#include "cli/command.h"
#include "cli/denoise_options.h"
#include "cli/json_file.h"
#include "cli/plane_flatness_json.h"
#include "cli/pose_error.h"
#include "cli/progress.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_modeling/model_builder.h"
#include "kinect3d_modeling/model_evaluation.h"
#include "kinect3d_modeling/model_writer.h"
#include "kinect3d_modeling/reconstruction_pipeline.h"
#include "kinect3d_registration/nearest_neighbour_search.h"
#include "ros/bag_frame_source.h"

namespace fs = std::filesystem;

namespace kinect3d::cli {
namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

int runReconstruct(int argc, char** argv) {
  const auto run_start = std::chrono::steady_clock::now();
  std::string input, out, segmentation, denoise_method, superres_method, target, coarse, fine, formats, reference;
  std::string sensor = "kinect1", fusion = "points", mesher = "auto", fusion_frames = "denoised";
  std::string model_poses = "estimated";
  bool planes = false;
  ModelBuilderParameters builder;
  AlignmentOptions alignment_options;
  std::string color = "blend";
  int superres_factor = 1, every = 1;
  size_t max_views = 0;
  po::options_description options("reconstruct options");
  options.add_options()("input", po::value(&input)->required(), "views folder, TUM RGB-D folder or .bag")(
      "out", po::value(&out)->required(), "output folder")(
      "segmentation", po::value(&segmentation)->default_value("auto"),
      "green-screen segmentation: auto (views without a mask), on, off")(
      "superres-factor", po::value(&superres_factor)->default_value(1), "depth super-resolution: 1 (off), 2, 4")(
      "superres-method", po::value(&superres_method)->default_value("edge"), "edge, bicubic, jbu, guided")(
      "target", po::value(&target)->default_value("model"),
      "register each view against the model or the previous view")("coarse", po::value(&coarse)->default_value("sift"),
                                                                   "coarse registration: sift, fpfh, none")(
      "fine", po::value(&fine)->default_value("icp-sift"), "fine registration: icp-sift, icp, point-to-plane")(
      "views", po::value(&max_views)->default_value(0), "use at most this many views (0 = all)")(
      "every", po::value(&every)->default_value(1), "use every k-th frame of the input")(
      "formats", po::value(&formats)->default_value("ply"),
      "mesh formats, comma-separated: ply, obj (OBJ + MTL, vertex colours), pcd")(
      "color", po::value(&color)->default_value(color),
      "vertex colours: blend (robust blend of the views that see each vertex), nearest (the best view's), "
      "fused (the fused points')")("sensor", po::value(&sensor)->default_value(sensor),
                                   "depth noise model (registration thresholds, fusion weights): kinect1, kinect2")(
      "fusion", po::value(&fusion)->default_value(fusion),
      "fusion of the views: points (noise-weighted voxel average + MLS), tsdf (volumetric, marching cubes)")(
      "mesher", po::value(&mesher)->default_value(mesher),
      "mesh: gp3 (greedy projection, small holes closed), poisson (watertight), tsdf (marching cubes of "
      "--fusion tsdf); auto = tsdf for --fusion tsdf, else gp3")(
      "fusion-voxel", po::value(&builder.fusion_voxel)->default_value(builder.fusion_voxel),
      "fusion voxel (m); 0 = voxel-footprints x the sensor pixel footprint at the views' median depth")(
      "voxel-footprints", po::value(&builder.voxel_footprints)->default_value(builder.voxel_footprints),
      "automatic fusion voxel in sensor pixel footprints")(
      "mls-radius", po::value(&builder.mls_radius)->default_value(builder.mls_radius),
      "MLS radius (m); 0 = mls-footprints x the footprint, < 0 = no MLS")(
      "mls-footprints", po::value(&builder.mls_footprints)->default_value(builder.mls_footprints),
      "automatic MLS radius in sensor pixel footprints")(
      "mls-normal-agreement", po::value(&builder.mls_normal_agreement)->default_value(builder.mls_normal_agreement),
      "weighted MLS leaves out neighbours whose normal's cosine with the query's is below this (another surface: "
      "a thin wall's other side); -1 keeps all")(
      "mls-weighted", po::value(&builder.mls_weighted)->default_value(builder.mls_weighted),
      "MLS weighs each fused point by its readings' summed 1 / sigma^2 (false: pcl::MovingLeastSquares, all alike)")(
      "mls-sample-voxels", po::value(&builder.mls_sample_voxels)->default_value(builder.mls_sample_voxels),
      "MLS fits (the model's points) at about one fused point per cell of this many fusion voxels (stratified); 0 = "
      "every point")("edge-margin",
                     po::value(&builder.sampling.edge_margin)->default_value(builder.sampling.edge_margin),
                     "sensor pixels removed at depth edges and the silhouette (0 keeps them)")(
      "min-confidence", po::value(&builder.min_confidence)->default_value(builder.min_confidence),
      "points fusion: drop voxels whose summed noise weight is below this fraction of the median's")(
      "min-incidence", po::value(&builder.sampling.min_incidence)->default_value(builder.sampling.min_incidence),
      "drop readings at incidence |cos| below this")(
      "fusion-frames", po::value(&fusion_frames)->default_value(fusion_frames),
      "the views fused: registered (what registration saw, super-resolved with --superres-factor), denoised "
      "(before super-resolution)")("max-hole-edges",
                                   po::value(&builder.max_hole_edges)->default_value(builder.max_hole_edges),
                                   "gp3: holes bounded by at most this many edges are closed (0 keeps them)")(
      "hole-normal-agreement", po::value(&builder.hole_normal_agreement)->default_value(builder.hole_normal_agreement),
      "gp3: a hole of more than --hole-check-edges edges is closed only when its rim's vertex normals agree with the "
      "fan's normal (mean cosine at least this; 0 closes every hole): openings (a mug's mouth, an unseen underside, "
      "gaps between parts) stay open")("hole-check-edges",
                                       po::value(&builder.hole_check_edges)->default_value(builder.hole_check_edges),
                                       "gp3: holes of at most this many edges are closed without the normal test")(
      "model-poses", po::value(&model_poses)->default_value(model_poses),
      "poses the model is fused with: estimated (registration + global alignment), truth (the input's ground "
      "truth, for diagnosis: separates the fusion error from the pose error; the pose errors are still reported)")(
      "planes", po::bool_switch(&planes),
      "with a reference: also the flatness of the model's planar faces (RANSAC planes of the reference, RMS of the "
      "model points within 3 mm of each face, 5 mm from its edges)")(
      "reference", po::value(&reference)->default_value(""),
      "reference surface (PLY/OBJ, object frame, metres) to evaluate against; default: the views folder's "
      "reference.ply");
  addDenoiseMethodOption(options, denoise_method);
  alignment_options.add(options);
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "reconstruct INPUT --out DIR [options]", options, pos, &vm)) return 0;
  if (superres_factor != 1 && superres_factor != 2 && superres_factor != 4) {
    throw InputError("--superres-factor must be 1, 2 or 4 (got " + std::to_string(superres_factor) + ")");
  }
  if (every < 1) throw InputError("--every must be >= 1");
  if (model_poses != "estimated" && model_poses != "truth")
    throw InputError("--model-poses must be estimated or truth (got '" + model_poses + "')");

  ReconstructionPipelineParameters params;
  params.segmentation = parseSegmentationMode(segmentation);
  params.denoiser.method = denoiseMethodFromString(denoise_method);
  params.superres.factor = superres_factor;
  params.superres.method = superResolutionMethodFromString(superres_method);
  params.registration.target = parseRegistrationTarget(target);
  params.registration.coarse = parseCoarseMethod(coarse);
  params.registration.fine = parseFineMethod(fine);
  params.registration.sift.noise = DepthNoiseModel::fromName(sensor);
  params.kept_frame = parseKeptFrame(fusion_frames);
  if (params.kept_frame == KeptFrame::kNone) throw InputError("--fusion-frames must be registered or denoised");
  builder.sampling.noise = params.registration.sift.noise;
  builder.fusion = parseFusionMethod(fusion);
  builder.mesher = mesher == "auto" ? (builder.fusion == FusionMethod::kTsdf ? MesherMethod::kTsdf : MesherMethod::kGp3)
                                    : parseMesherMethod(mesher);
  if (builder.mesher == MesherMethod::kTsdf && builder.fusion != FusionMethod::kTsdf)
    throw InputError("--mesher tsdf meshes the TSDF volume: it needs --fusion tsdf");
  params.alignment = alignment_options.resolve();
  const bool global_alignment = params.alignment.method != GlobalMethod::kNone;
  builder.color.mode = parseColorBlendMode(color);

  std::unique_ptr<FrameSource> source =
      isBagPath(input) ? std::unique_ptr<FrameSource>(std::make_unique<BagFrameSource>(input)) : openFrameFolder(input);
  fs::create_directories(out);
  std::printf("reconstructing %s (%s, %zu frames) -> %s\n", source->path().c_str(), source->kind().c_str(),
              source->size(), out.c_str());

  ReconstructionPipeline pipeline(params);
  struct UsedView {
    size_t frame = 0;
    double stamp = 0.0;
    std::optional<Eigen::Isometry3d> truth;  ///< relative to the first used view with ground truth
    nlohmann::json json;
  };
  std::vector<UsedView> used_views;  // one per pipeline outcome
  nlohmann::json views_json = nlohmann::json::array();
  std::optional<Eigen::Isometry3d> gt0;
  size_t used = 0;
  const size_t planned =
      max_views > 0 ? std::min(max_views, (source->size() + every - 1) / every) : (source->size() + every - 1) / every;
  ProgressBar progress(planned, "views");
  std::map<std::string, double> stage_ms;
  // The next views are read, segmented and denoised on two more threads while this one registers
  // (ReconstructionPipeline::addViews); what the reading thread learns about each view waits in `read`.
  struct ReadView {
    size_t frame = 0;
    double stamp = 0.0;
    std::optional<Eigen::Isometry3d> truth;
  };
  std::mutex read_mutex;
  std::map<uint32_t, ReadView> read;
  size_t next_frame = 0;
  pipeline.addViews(
      [&](RGBDFrame& frame) {
        for (; next_frame < source->size(); next_frame += every) {
          if (max_views > 0 && used >= max_views) return false;
          const size_t i = next_frame;
          try {
            frame = source->read(i);
          } catch (const InputError& e) {
            std::fprintf(stderr, "warning: frame %zu skipped: %s\n", i, e.what());
            std::lock_guard<std::mutex> lock(read_mutex);
            views_json.push_back({{"frame", i}, {"registered", false}, {"status", e.what()}});
            continue;
          }
          frame.view_id = static_cast<uint32_t>(used++);
          ReadView r;
          r.frame = i;
          r.stamp = frame.stamp;
          // Ground truth relative to the first used view, which is our `object` frame.
          if (const auto gt = source->groundTruth(i)) {
            if (!gt0) gt0 = *gt;
            r.truth = gt0->inverse() * *gt;
          }
          std::lock_guard<std::mutex> lock(read_mutex);
          read[frame.view_id] = r;
          next_frame += every;
          return true;
        }
        return false;
      },
      [&](const ViewOutcome& outcome) {
        for (const auto& [stage, ms] : outcome.milliseconds) stage_ms[stage] += ms;
        const PairwiseResult& r = outcome.registration.result;
        ReadView view;
        size_t done = 0;
        {
          std::lock_guard<std::mutex> lock(read_mutex);
          view = read.at(outcome.view_id);
          read.erase(outcome.view_id);
          done = outcome.view_id + 1;
        }
        UsedView u;
        u.frame = view.frame;
        u.stamp = view.stamp;
        u.truth = view.truth;
        u.json = {{"frame", view.frame},
                  {"view", outcome.view_id},
                  {"registered", outcome.registered},
                  {"status", outcome.status},
                  {"sift_matches", r.sift_matches},
                  {"ransac_inliers", r.ransac_inliers},
                  {"coarse_method", r.coarse_method},
                  {"icp_iterations", r.icp_iterations},
                  {"fitness", r.fitness},
                  {"rmse", r.rmse},
                  {"milliseconds", outcome.milliseconds}};
        used_views.push_back(std::move(u));
        char line[512];
        std::snprintf(line, sizeof line, "  view %3u: %-10s %s", outcome.view_id,
                      outcome.registered ? "registered" : "NOT MERGED", outcome.status.c_str());
        // On a terminal the bar replaces the per-view lines; views that were not merged stay visible.
        progress.update(
            done, "view " + std::to_string(outcome.view_id) + (outcome.registered ? " registered" : " NOT MERGED"),
            line, !outcome.registered);
      });
  progress.update(used, "global alignment");

  nlohmann::json alignment_json;
  if (global_alignment) {
    GlobalAlignmentResult alignment;
    pipeline.align(alignment);
    stage_ms["alignment"] = alignment.milliseconds;
    progress.finish();
    std::printf("global alignment: %s (%.0f ms)\n", alignment.status.c_str(), alignment.milliseconds);
    if (params.alignment.method == GlobalMethod::kPoseGraph)
      std::printf("global alignment motion: %s\n", alignment.motion_reason.c_str());
    for (const ViewOutcome& o : pipeline.outcomes())
      if (o.pose_status != ViewPoseStatus::kRegistered && !o.pose_message.empty())
        std::printf("  view %3u: %s\n", o.view_id, o.pose_message.c_str());
    alignment_json = {{"aligned", alignment.aligned},
                      {"status", alignment.status},
                      {"start_view", alignment.start_view},
                      {"end_view", alignment.end_view},
                      {"overlap", alignment.loop.overlap},
                      {"sift_pairs", alignment.sift_inliers},
                      {"rounds", alignment.iterations},
                      {"converged", alignment.converged},
                      {"correction_deg", alignment.correction_deg},
                      {"milliseconds", alignment.milliseconds},
                      {"method", toString(params.alignment.method)},
                      {"motion", toString(alignment.motion_used)},
                      {"motion_reason", alignment.motion_reason},
                      {"edges", alignment.edges},
                      {"loop_edges", alignment.loop_edges},
                      {"outlier_edges", alignment.outlier_edges},
                      {"recovered_views", alignment.recovered_views}};
  }

  std::vector<StampedPose> poses;
  std::vector<ModelViewInput> model_views;
  std::vector<double> rot_errors, trans_errors, pairwise_rot_errors;
  for (size_t k = 0; k < used_views.size(); ++k) {
    const ViewOutcome& outcome = pipeline.outcomes()[k];
    UsedView& u = used_views[k];
    u.json["pose_status"] = toString(outcome.pose_status);
    if (!outcome.pose_message.empty()) u.json["pose_message"] = outcome.pose_message;
    if (outcome.inModel()) {
      StampedPose p;
      p.stamp = u.stamp;
      p.pose = Eigen::Isometry3d(outcome.pose);
      poses.push_back(p);
      model_views.push_back({outcome.registration.cloud, outcome.pose, outcome.frame});
      if (model_poses == "truth") {
        if (!u.truth)
          throw InputError("--model-poses truth: frame " + std::to_string(u.frame) + " has no ground truth");
        model_views.back().pose = u.truth->matrix();
      }
      if (u.truth) {
        // At the camera centre (the view frame's origin), as the report has always given it.
        const PoseError error = poseError(p.pose.matrix(), u.truth->matrix());
        const double rot = error.rotation_deg, trans = error.translation_mm;
        const double pairwise_rot = poseError(outcome.registration.pose, u.truth->matrix()).rotation_deg;
        u.json["rotation_error_deg"] = rot;
        u.json["translation_error_mm"] = trans;
        u.json["pairwise_rotation_error_deg"] = pairwise_rot;
        rot_errors.push_back(rot);
        trans_errors.push_back(trans);
        pairwise_rot_errors.push_back(pairwise_rot);
      }
    }
    views_json.push_back(u.json);
  }
  const size_t registered = model_views.size();
  progress.finish();
  size_t recovered = 0;
  for (const ViewOutcome& o : pipeline.outcomes()) recovered += o.inModel() && !o.registered ? 1 : 0;
  std::printf("registered %zu of %zu views (%zu of them by global alignment's second chance or a known step)\n",
              registered, used, recovered);
  nlohmann::json report = {{"input", source->path()},
                           {"kind", source->kind()},
                           {"options",
                            {{"segmentation", segmentation},
                             {"denoise_method", denoise_method},
                             {"superres_factor", superres_factor},
                             {"superres_method", superres_method},
                             {"target", target},
                             {"coarse", coarse},
                             {"fine", fine},
                             {"sensor", sensor},
                             {"fusion", fusion},
                             {"mesher", toString(builder.mesher)},
                             {"fusion_frames", fusion_frames},
                             {"model_poses", model_poses},
                             {"global", alignment_options.method},
                             {"motion", alignment_options.motion},
                             {"turntable_step_deg", params.alignment.turntable_step_deg},
                             {"color", color},
                             {"every", every}}},
                           {"global_alignment", alignment_json},
                           {"views", views_json},
                           {"views_used", used},
                           {"views_registered", registered},
                           {"views_recovered", recovered}};
  writeTumTrajectory((fs::path(out) / "poses.txt").string(), poses, "kinect3d reconstruct: view -> object");

  if (registered > 0) {
    BuiltModel model;
    std::printf("building the model (fusion, MLS, meshing, colour) ...\n");
    std::fflush(stdout);
    if (reference.empty()) {
      if (const auto* views = dynamic_cast<const ViewsFolder*>(source.get())) reference = views->referencePath();
    }
    // The evaluation against the reference reads only the model's points: it runs on a thread of its own from
    // the moment they are final, beside the meshing (GP3 grows its mesh on one core), and is printed after
    // the model as before. Its figures do not depend on the threads (ModelEvaluator sums in a fixed order).
    struct Evaluation {
      TriangleMesh reference;
      ModelEvaluation e;
      std::optional<PlaneFlatness> planes;
      std::unique_ptr<NearestNeighbourSearch> samples;  ///< dense reference samples, for the holes' fan centres
      double milliseconds = 0;
    };
    std::future<Evaluation> evaluation;
    ModelBuilder(builder).compute(model_views, model, [&](ViewCloud::ConstPtr points) {
      if (reference.empty()) return;
      evaluation = std::async(std::launch::async, [points, &reference, planes] {
        const auto evaluation_start = std::chrono::steady_clock::now();
        Evaluation ev;
        ev.reference = loadMesh(reference);
        ModelEvaluator().compute(*points, ev.reference, ev.e);
        ViewCloud samples;
        for (const Eigen::Vector3f& x : sampleMeshSurface(ev.reference, 1e7, 1)) {
          ViewPoint p;
          p.getVector3fMap() = x;
          samples.push_back(p);
        }
        ev.samples = std::make_unique<NearestNeighbourSearch>(samples);
        if (planes) ev.planes = planeFlatness(*points, ev.reference);
        ev.milliseconds = millisecondsSince(evaluation_start);
        return ev;
      });
    });
    for (const auto& [step, ms] : model.milliseconds) stage_ms[step] = ms;
    auto write_start = std::chrono::steady_clock::now();
    std::vector<std::string> wanted = {"cloud_ply"};
    std::stringstream list(formats);
    for (std::string f; std::getline(list, f, ',');) wanted.push_back(f);
    const std::vector<std::string> written = writeModel(model, out, wanted);
    stage_ms["write"] = millisecondsSince(write_start);
    const MeshQuality& q = model.quality;
    std::string model_ms;
    for (const auto& [stage, ms] : model.milliseconds) model_ms += " " + stage + " " + std::to_string(std::lround(ms));
    std::printf(
        "model (%s fusion, %s mesh, voxel %.2f mm, MLS %.2f mm): %zu fused points, %zu model points, %zu triangles, "
        "%zu boundary edges (%.2f %%)%s; ms:%s\n",
        toString(builder.fusion).c_str(), toString(builder.mesher).c_str(), 1000 * model.voxel, 1000 * model.mls_radius,
        model.fused->size(), model.smoothed->size(), model.triangles(), q.boundary_edges, 100 * q.boundaryFraction(),
        q.watertight() ? ", watertight" : "", model_ms.c_str());
    report["model"] = {{"fusion", toString(builder.fusion)},
                       {"mesher", toString(builder.mesher)},
                       {"voxel_m", model.voxel},
                       {"mls_radius_m", model.mls_radius},
                       {"removed_edge_pixels", model.removed_edge_pixels},
                       {"fused_points", model.fused->size()},
                       {"points", model.smoothed->size()},
                       {"triangles", model.triangles()},
                       {"mesh_quality",
                        {{"vertices", q.vertices},
                         {"boundary_edges", q.boundary_edges},
                         {"boundary_fraction", q.boundaryFraction()},
                         {"non_manifold_edges", q.non_manifold_edges},
                         {"inconsistent_edges", q.inconsistent_edges},
                         {"degenerate", q.degenerate},
                         {"duplicate", q.duplicate},
                         {"nan_vertices", q.nan_vertices},
                         {"uncoloured", q.uncoloured},
                         {"components", q.components},
                         {"watertight", q.watertight()}}},
                       {"milliseconds", model.milliseconds},
                       {"color",
                        {{"mode", color},
                         {"coloured_vertices", model.color.coloured},
                         {"unseen_vertices", model.color.unseen},
                         {"mean_views", model.color.mean_views},
                         {"rejected_samples", model.color.rejected_samples},
                         {"occluded_samples", model.color.occluded_samples}}},
                       {"files", written}};
    std::printf(
        "colour (%s): %zu of %zu vertices from the views (%.1f views each), %zu seen by none, %zu samples "
        "rejected as outliers\n",
        color.c_str(), model.color.coloured, model.color.vertices, model.color.mean_views, model.color.unseen,
        model.color.rejected_samples);
    size_t closed = 0, largest_hole = 0;
    float widest_hole = 0.f;
    // [edges, across (mm), normal agreement, closed, centre x y z (m)] per hole found (+ centre to reference mm)
    nlohmann::json holes = nlohmann::json::array();
    for (const ClosedHole& h : model.holes) {
      holes.push_back(
          {h.edges, 1000.0 * h.diameter, h.normal_agreement, h.closed, h.centre.x(), h.centre.y(), h.centre.z()});
      if (!h.closed) continue;
      ++closed;
      largest_hole = std::max(largest_hole, h.edges);
      widest_hole = std::max(widest_hole, h.diameter);
    }
    report["model"]["holes_closed"] = {{"count", closed},
                                       {"left_open", model.holes.size() - closed},
                                       {"largest_edges", largest_hole},
                                       {"widest_mm", 1000.0 * widest_hole},
                                       {"holes", holes}};
    if (!model.holes.empty())
      std::printf(
          "holes closed: %zu, the largest of %zu edges, the widest %.1f mm across; %zu left open (the rim's normals "
          "along the fan: an opening, not a hole in the surface)\n",
          closed, largest_hole, 1000.0 * widest_hole, model.holes.size() - closed);
    if (evaluation.valid()) {
      const auto wait_start = std::chrono::steady_clock::now();
      const Evaluation ev = evaluation.get();
      stage_ms["evaluation_wait"] = millisecondsSince(wait_start);
      const ModelEvaluation& e = ev.e;
      std::printf("against %s: RMSE %.3f mm (eq. 3.7), median %.3f mm, 95%% %.3f mm, completeness %.1f %%\n",
                  reference.c_str(), e.rmse_mm, e.median_mm, e.p95_mm, 100.0 * e.completeness);
      report["evaluation"] = {{"reference", reference},   {"rmse_mm", e.rmse_mm}, {"mean_mm", e.mean_mm},
                              {"median_mm", e.median_mm}, {"p95_mm", e.p95_mm},   {"completeness", e.completeness}};
      // The closed holes' fan centres against the reference: a fan that bridges a real gap or concavity has
      // its centre off the surface (a hole in a smooth surface has it within its sag, r^2 / 2R).
      if (!model.holes.empty()) {
        const NearestNeighbourSearch& search = *ev.samples;
        std::vector<double> off;
        for (size_t i = 0; i < model.holes.size(); ++i) {
          int index = -1;
          float sq = 0.f;
          search.nearest(model.holes[i].centre, index, sq);
          report["model"]["holes_closed"]["holes"][i].push_back(1000.0 * std::sqrt(sq));
          if (model.holes[i].closed) off.push_back(1000.0 * std::sqrt(sq));
        }
        if (!off.empty()) {
          std::sort(off.begin(), off.end());
          const double p95 = off[std::min(off.size() - 1, off.size() * 95 / 100)];
          std::printf("closed holes' centres to the reference: median %.3f mm, 95%% %.3f mm, max %.3f mm\n",
                      off[off.size() / 2], p95, off.back());
          report["evaluation"]["hole_centres"] = {
              {"median_mm", off[off.size() / 2]}, {"p95_mm", p95}, {"max_mm", off.back()}};
        }
      }
      if (ev.planes) {
        const PlaneFlatness& flat = *ev.planes;
        std::string per_face;
        for (const FaceFlatness& f : flat.faces) {
          if (std::isfinite(f.rms_mm)) per_face += " " + std::to_string(f.rms_mm).substr(0, 5);
        }
        std::printf(
            "planar faces: %zu found, plane RMS %.3f mm (to the reference planes %.3f mm) over %zu points; "
            "per face:%s\n",
            flat.faces.size(), flat.rms_mm, flat.rms_to_reference_mm, flat.model_points, per_face.c_str());
        report["evaluation"]["planes"] = planeFlatnessJson(flat);
        report["evaluation"]["planes"]["model_points"] = flat.model_points;
      }
      stage_ms["evaluation"] = ev.milliseconds;  // its own wall time, beside the meshing
    }
    for (const auto& p : written) std::printf("wrote %s\n", p.c_str());
  } else {
    std::fprintf(stderr, "warning: no view was registered; no model written\n");
  }
  if (!rot_errors.empty()) {
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    const double worst = *std::max_element(rot_errors.begin(), rot_errors.end());
    const double pairwise_worst = *std::max_element(pairwise_rot_errors.begin(), pairwise_rot_errors.end());
    std::printf(
        "pose error vs ground truth: median %.3f deg / %.3f mm, last view %.3f deg / %.3f mm, worst %.3f deg"
        " (pairwise only: median %.3f deg, last %.3f deg, worst %.3f deg)\n",
        median(rot_errors), median(trans_errors), rot_errors.back(), trans_errors.back(), worst,
        median(pairwise_rot_errors), pairwise_rot_errors.back(), pairwise_worst);
    report["pose_error"] = {{"median_rotation_deg", median(rot_errors)},
                            {"median_translation_mm", median(trans_errors)},
                            {"last_rotation_deg", rot_errors.back()},
                            {"last_translation_mm", trans_errors.back()},
                            {"worst_rotation_deg", worst},
                            {"pairwise_median_rotation_deg", median(pairwise_rot_errors)},
                            {"pairwise_last_rotation_deg", pairwise_rot_errors.back()},
                            {"pairwise_worst_rotation_deg", pairwise_worst}};
  }
  stage_ms["total"] = millisecondsSince(run_start);
  const double peak_mb = peakRssMb();
  report["milliseconds"] = stage_ms;
  report["peak_rss_mb"] = peak_mb;
  std::string timing;
  for (const auto& [stage, ms] : stage_ms) {
    char item[96];
    std::snprintf(item, sizeof item, "%s%s %.0f", timing.empty() ? "" : ", ", stage.c_str(), ms);
    timing += item;
  }
  std::printf("time (ms): %s; peak memory %.0f MB\n", timing.c_str(), peak_mb);
  const std::string report_path = (fs::path(out) / "report.json").string();
  writeJsonFile(report_path, report, "reconstruction report");
  std::printf("wrote %s/poses.txt and %s\n", out.c_str(), report_path.c_str());
  return registered > 0 ? 0 : 1;
}

}  // namespace

KINECT3D_COMMAND("reconstruct", "the whole pipeline on a views folder, TUM folder or bag: a coloured mesh",
                 runReconstruct);

}  // namespace kinect3d::cli
