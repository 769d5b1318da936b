// kinect3d bench alignment: global alignment (thesis 3.2.3 and issue 11's pose graph) on simulated
// turntable scans with exact ground truth. For each sensor, view count, object and texture (textured:
// the object's own colours or the procedural print; plain: one colour, TurntableSimulatorParams::plain)
// the views are denoised as `kinect3d reconstruct` denoises them (--denoise-method, by default the stage's
// trilateral filter of ch. 4; none: registered as simulated), the scan is registered once by IncrementalRegistration
// (the stage's defaults, or the register options given), the AlignmentView list is built as
// ReconstructionPipeline::align builds it (registration's clouds and SIFT features), and every method runs on that same
// input:
//   none                  the pairwise poses (GlobalMethod::kNone)
//   elch                  the thesis' loop closure + SLERP distribution (GlobalMethod::kElch)
//   posegraph             the pose graph, free motion (kPoseGraph, MotionModel::kFree)
//   posegraph+turntable   the pose graph with the turntable model (kPoseGraph, kTurntable)
//   posegraph+auto        the pose graph, the motion model chosen by the fit (kPoseGraph, kAuto)
//   posegraph+step        the turntable model with the known step 360/N (turntable_step_deg)
//   pcl-elch, pcl-lum     PCL's ELCH and LUM set up for objects (pcl_alignment_baselines.h)
//   METHOD/refine, METHOD/norefine   a posegraph method with the multi-view refinement on / off
//                         (PoseGraphAlignmentParameters::refine_views), whatever --refine-views says
// Scoring: the estimated trajectory is aligned to the ground truth by one rigid transform, the one that
// puts view 0 on its true pose (view 0's optical frame is the object frame in which the model and the
// reference surface live; pairwise registration fixes it, so for most methods the transform is the
// identity). A view "has a pose" when its status is registered, recovered or from-step; "flagged" when
// undetermined or failed; "silent" when it has a pose more than 2 deg or 5 mm off (translation error: how
// far apart the estimate and the truth put the view's cloud centroid). Rotation errors (median, max,
// last view = the last view with a pose) are over views 1..N-1 with a pose. The model (ModelBuilder) of
// the views with a pose is scored by ModelEvaluator against the simulator's reference surface, as
// `kinect3d reconstruct` does (the denoised views fused, its default --fusion-frames denoised; --no-model
// skips it). Times are CPU milliseconds of this process for the
// global step (incl. the baselines' correspondence search), wall milliseconds in the JSON.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "cli/alignment_options.h"
#include "cli/bench.h"
#include "cli/bench_turntable.h"
#include "cli/denoise_options.h"
#include "cli/json_file.h"
#include "cli/pcl_alignment_baselines.h"
#include "cli/pose_error.h"
#include "cli/registration_options.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_modeling/model_builder.h"
#include "kinect3d_modeling/model_evaluation.h"
#include "kinect3d_registration/global_alignment.h"
#include "kinect3d_registration/incremental_registration.h"

namespace kinect3d::cli {
namespace {

const std::vector<std::string> kMethods = {"none",           "elch",           "posegraph", "posegraph+turntable",
                                           "posegraph+auto", "posegraph+step", "pcl-elch",  "pcl-lum"};

bool hasPose(ViewPoseStatus s) {
  return s == ViewPoseStatus::kRegistered || s == ViewPoseStatus::kRecovered || s == ViewPoseStatus::kFromStep;
}

/// A scan registered once: what every method starts from.
struct RegisteredScan {
  std::vector<AlignmentView> views;                      ///< As ReconstructionPipeline::align builds them.
  std::vector<size_t> frame_of;                          ///< Scan view of each alignment view.
  std::vector<Eigen::Vector3d> centroid;                 ///< Of each scan view's cloud, view frame.
  std::vector<std::shared_ptr<const RGBDFrame>> frames;  ///< Each scan view's frame, for the model's fusion.
  double cpu_ms = 0.0;                                   ///< Registration of all views.
  int registered = 0;                                    ///< Views pairwise registration reported successful.
};

RegisteredScan registerScan(const BenchScan& scan, const IncrementalRegistrationParameters& parameters) {
  RegisteredScan out;
  out.centroid.assign(scan.frames.size(), Eigen::Vector3d::Zero());
  for (const RGBDFrame& f : scan.frames) out.frames.push_back(std::make_shared<const RGBDFrame>(f));
  IncrementalRegistration registration(parameters);
  const double t0 = cpuMilliseconds();
  for (size_t i = 0; i < scan.frames.size(); ++i) {
    RegisteredViewResult r;
    try {
      registration.addView(scan.frames[i], r);
    } catch (const InputError& e) {
      std::fprintf(stderr, "bench alignment: view %zu: %s\n", i, e.what());
      continue;
    }
    if (!r.cloud) continue;  // as the pipeline: a view that never reached registration is no alignment view
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : *r.cloud) c += p.getVector3fMap().cast<double>();
    if (!r.cloud->empty()) out.centroid[i] = c / r.cloud->size();
    AlignmentView v;
    v.view_id = scan.frames[i].view_id;
    v.pose = r.pose;
    v.cloud = r.cloud;
    v.registered = r.result.success;
    v.features = r.result.success ? r.features : nullptr;
    out.registered += r.result.success;
    out.views.push_back(v);
    out.frame_of.push_back(i);
  }
  out.cpu_ms = cpuMilliseconds() - t0;
  return out;
}

/// One edge of a pose graph against the ground truth.
struct EdgeReport {
  int source = 0, target = 0;  ///< Scan views.
  bool loop = false, outlier = false;
  double chi2 = NAN;
  double rot_deg = NAN, trans_mm = NAN;  ///< The measured relative pose against the true one.
  double turn_deg = NAN;                 ///< The part of rot_deg about the true turntable axis (signed).
  double weight_deg = NAN;               ///< 1-sigma rotation of the edge's information (its stiffest rotation).
};

/// One method's output on one scan, per scan view.
struct MethodOutput {
  std::vector<Eigen::Matrix4d> poses;
  std::vector<ViewPoseStatus> status;
  std::vector<EdgeReport> edges;  ///< posegraph: its edges, scored in score().
  GlobalAlignmentResult graph;    ///< posegraph: the result, for the edges.
  double cpu_ms = 0.0, wall_ms = 0.0;
  std::map<std::string, double> phase_ms;  ///< posegraph: wall ms of each phase (GlobalAlignmentResult).
  std::string note, motion_used, motion_reason;
};

MethodOutput runMethod(const std::string& method_name, const RegisteredScan& reg, size_t views,
                       const GlobalAlignmentParameters& base, const PclAlignmentParameters& pcl) {
  const std::string method = method_name.substr(0, method_name.find('/'));
  MethodOutput out;
  out.poses.assign(views, Eigen::Matrix4d::Identity());
  out.status.assign(views, ViewPoseStatus::kFailed);
  std::vector<Eigen::Matrix4d> poses;
  std::vector<ViewPoseStatus> status;
  const double cpu0 = cpuMilliseconds();
  const auto wall0 = std::chrono::steady_clock::now();
  if (method == "pcl-elch" || method == "pcl-lum") {
    PclAlignmentResult r;
    (method == "pcl-elch" ? pclElch : pclLum)(reg.views, pcl, r);
    poses = r.poses;
    // PCL's methods do not judge views: a view has a pose when pairwise registration said so.
    for (const AlignmentView& v : reg.views)
      status.push_back(v.registered ? ViewPoseStatus::kRegistered : ViewPoseStatus::kFailed);
    out.note = r.status;
  } else {
    GlobalAlignmentParameters p = base;
    const size_t slash = method_name.find('/');
    if (slash != std::string::npos) p.posegraph.refine_views = method_name.substr(slash + 1) == "refine";
    p.method = method == "none"   ? GlobalMethod::kNone
               : method == "elch" ? GlobalMethod::kElch
                                  : GlobalMethod::kPoseGraph;
    p.motion = method == "posegraph+turntable" || method == "posegraph+step" ? MotionModel::kTurntable
               : method == "posegraph+auto"                                  ? MotionModel::kAuto
                                                                             : MotionModel::kFree;
    p.turntable_step_deg = method == "posegraph+step" ? 360.0 / views : 0.0;
    GlobalAlignmentResult r;
    GlobalAlignment(p).compute(reg.views, r);
    poses = r.poses;
    status = r.view_status;
    out.note = r.status;
    if (p.method == GlobalMethod::kPoseGraph) {
      for (size_t k = 0; k < r.graph_edges.size(); ++k) {
        const PoseGraphEdge& e = r.graph_edges[k];
        EdgeReport er;
        er.source = static_cast<int>(reg.frame_of[e.source]);
        er.target = static_cast<int>(reg.frame_of[e.target]);
        er.loop = e.loop;
        if (k < r.edge_chi2.size()) er.chi2 = r.edge_chi2[k], er.outlier = r.edge_outlier[k];
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e.information.topLeftCorner<3, 3>());
        er.weight_deg = 180.0 / M_PI / std::sqrt(std::max(1e-30, eig.eigenvalues()(0)));
        out.edges.push_back(er);
      }
      out.graph = r;
      out.motion_used = toString(r.motion_used);
      out.motion_reason = r.motion_reason;
      out.phase_ms = r.phase_milliseconds;
    }
  }
  out.cpu_ms = cpuMilliseconds() - cpu0;
  out.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  if (poses.size() != reg.views.size() || status.size() != reg.views.size()) {
    throw std::logic_error("bench alignment: " + method + " returned " + std::to_string(poses.size()) + " poses and " +
                           std::to_string(status.size()) + " statuses for " + std::to_string(reg.views.size()) +
                           " views");
  }
  for (size_t k = 0; k < reg.views.size(); ++k) {
    out.poses[reg.frame_of[k]] = poses[k];
    out.status[reg.frame_of[k]] = status[k];
  }
  return out;
}

struct Row {
  std::vector<EdgeReport> edges;
  std::string sensor, object, texture, group, method;
  int views = 0, registered = 0, flagged = 0, silent = 0;
  std::vector<double> rot_deg, trans_mm;  ///< Per scan view after the alignment; NaN without a pose.
  std::vector<double> turn_deg;           ///< The part of rot_deg about the true turntable axis (signed).
  std::vector<std::string> status;
  double rot_median = NAN, rot_max = NAN, last_deg = NAN, last_mm = NAN;
  double rmse_mm = NAN, completeness = NAN;
  int model_views = 0;
  double cpu_ms = 0, wall_ms = 0, registration_cpu_ms = 0;
  std::map<std::string, double> phase_ms;
  std::string note, motion_used, motion_reason;
};

void score(const BenchScan& scan, const RegisteredScan& reg, const MethodOutput& out,
           const ModelBuilderParameters* model, Row& row) {
  const size_t n = scan.frames.size();
  row.views = static_cast<int>(n);
  // The one rigid alignment: view 0 onto its true pose.
  const Eigen::Matrix4d align = scan.truth[0] * out.poses[0].inverse();
  TurntableFit true_axis;
  TurntableFitter().compute(scan.truth, Eigen::Vector3d::Zero(), true_axis);
  std::vector<double> rot;
  std::vector<ModelViewInput> model_views;
  for (size_t k = 0; k < n; ++k) {
    const bool posed = hasPose(out.status[k]);
    row.status.push_back(toString(out.status[k]));
    row.registered += posed;
    row.flagged += !posed;
    if (!posed) {
      row.rot_deg.push_back(NAN);
      row.trans_mm.push_back(NAN);
      row.turn_deg.push_back(NAN);
      continue;
    }
    const Eigen::Matrix4d est = align * out.poses[k];
    const PoseError error = poseError(est, scan.truth[k], reg.centroid[k]);
    const double deg = error.rotation_deg, mm = error.translation_mm;
    row.rot_deg.push_back(deg);
    row.trans_mm.push_back(mm);
    row.turn_deg.push_back(twistAngle(est * scan.truth[k].inverse(), true_axis.axis.direction) * 180.0 / M_PI);
    row.silent += deg > 2.0 || mm > 5.0;
    if (k > 0) {
      rot.push_back(deg);
      row.last_deg = deg;
      row.last_mm = mm;
    }
  }
  row.rot_median = percentile(rot, 0.5);
  row.rot_max = rot.empty() ? NAN : *std::max_element(rot.begin(), rot.end());
  row.edges = out.edges;
  for (size_t k = 0; k < out.edges.size(); ++k) {
    EdgeReport& er = row.edges[k];
    const PoseGraphEdge& e = out.graph.graph_edges[k];
    const Eigen::Matrix4d truth = scan.truth[er.target].inverse() * scan.truth[er.source];
    const PoseError error = poseError(e.transform, truth, e.centre);
    er.rot_deg = error.rotation_deg;
    er.trans_mm = error.translation_mm;
    const Eigen::Vector3d axis_in_target =
        scan.truth[er.target].topLeftCorner<3, 3>().transpose() * true_axis.axis.direction;
    er.turn_deg = twistAngle(e.transform * truth.inverse(), axis_in_target) * 180.0 / M_PI;
  }
  if (!model) return;
  for (size_t a = 0; a < reg.views.size(); ++a) {
    const size_t k = reg.frame_of[a];
    if (hasPose(out.status[k]) && reg.views[a].cloud && !reg.views[a].cloud->empty())
      model_views.push_back({reg.views[a].cloud, align * out.poses[k], reg.frames[k]});
  }
  row.model_views = static_cast<int>(model_views.size());
  if (model_views.empty()) return;
  try {
    BuiltModel built;
    ModelBuilder(*model).compute(model_views, built);
    ModelEvaluation e;
    ModelEvaluator().compute(*built.smoothed, scan.reference, e);
    row.rmse_mm = e.rmse_mm;
    row.completeness = e.completeness;
  } catch (const InputError& e) {
    std::fprintf(stderr, "bench alignment: no model for %s %s %s: %s\n", row.object.c_str(), row.texture.c_str(),
                 row.method.c_str(), e.what());
  }
}

std::vector<std::string> rowCells(const Row& r) {
  using T = BenchTable;
  return {r.sensor,
          std::to_string(r.views),
          r.object,
          r.texture,
          r.method,
          std::to_string(r.registered) + "/" + std::to_string(r.views),
          std::to_string(r.flagged),
          std::to_string(r.silent),
          T::number(r.rot_median, 3),
          T::number(r.rot_max, 3),
          T::number(r.last_deg, 3),
          T::number(r.rmse_mm, 3),
          T::number(r.cpu_ms, 0)};
}

const std::vector<std::string> kRowHeader = {"sensor",     "views",   "object", "texture", "method",
                                             "registered", "flagged", "silent", "rot_med", "rot_max",
                                             "last",       "rmse_mm", "ms"};

int runBenchAlignment(int argc, char** argv) {
  std::string meshes = "../shared/data/meshes", views_list = "15,30", sensors = "kinect1",
              objects_list = "box,mug,plain-cylinder,bunny", textures_list = "textured,plain",
              methods_list = "none,elch,posegraph,posegraph+turntable,posegraph+step,pcl-elch,pcl-lum", json;
  std::string denoise_method;
  double distance = 0.7;
  bool no_model = false, verbose = false;
  std::string all_methods;
  for (const auto& m : kMethods) all_methods += (all_methods.empty() ? "" : ",") + m;
  po::options_description options("bench alignment options");
  options.add_options()  //
      ("meshes", po::value(&meshes)->default_value(meshes),
       "the shared meshes (bunny, dragon, linemod/obj_*.ply); skipped when absent")                               //
      ("views", po::value(&views_list)->default_value(views_list), "views per 360 degree scan, comma-separated")  //
      ("sensor", po::value(&sensors)->default_value(sensors), "kinect1,kinect2")                                  //
      ("objects", po::value(&objects_list)->default_value(objects_list),
       "built-ins (box, mug, cylinder, plain-cylinder), shared meshes (bunny, dragon, obj_000001, ...), meshes "
       "(every shared mesh), all")  //
      ("textures", po::value(&textures_list)->default_value(textures_list),
       "textured (own colours or the procedural print), plain (one colour); the plain cylinder is only plain, "
       "and plain 'cylinder' is the plain-cylinder (skipped)")                                        //
      ("methods", po::value(&methods_list)->default_value(methods_list), all_methods.c_str())         //
      ("distance", po::value(&distance)->default_value(distance), "camera to turntable axis (m)")     //
      ("no-model", po::bool_switch(&no_model), "skip the model and its RMSE (the slow part)")         //
      ("verbose", po::bool_switch(&verbose), "print every view's status and error for every method")  //
      ("json", po::value(&json), "write the results here");
  addDenoiseMethodOption(options, denoise_method);
  RegistrationOptions stage;
  po::options_description stage_options("pairwise registration (the stage's options, as `kinect3d register`)");
  stage.add(stage_options, /*with_sensor=*/false);
  options.add(stage_options);
  AlignmentOptions alignment;
  po::options_description alignment_options(
      "global alignment (as `kinect3d align`; --global, --motion, --turntable-step-deg are set by each method)");
  alignment.add(alignment_options);
  options.add(alignment_options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "bench alignment [--views 15,30,45,60,75] [--sensor kinect1,kinect2] [--objects all] "
                    "[--textures textured,plain] [--denoise-method trilateral|none|...] [--meshes DIR] [--no-model] "
                    "[--json OUT]",
                    options, pos, &vm))
    return 0;
  const std::vector<std::string> methods = splitList(methods_list), textures = splitList(textures_list);
  for (const std::string& m : methods) {
    const std::string base_method = m.substr(0, m.find('/'));
    if (std::find(kMethods.begin(), kMethods.end(), base_method) == kMethods.end())
      throw InputError("bench alignment: unknown method '" + m + "' (known: " + all_methods + ")");
    if (base_method != m && (base_method.rfind("posegraph", 0) != 0 || (m.substr(base_method.size()) != "/refine" &&
                                                                        m.substr(base_method.size()) != "/norefine")))
      throw InputError("bench alignment: '" + m + "': only posegraph methods take /refine or /norefine");
  }
  for (const std::string& t : textures)
    if (t != "textured" && t != "plain")
      throw InputError("bench alignment: --textures takes textured and/or plain, not '" + t + "'");
  std::vector<int> view_counts;
  for (const std::string& v : splitList(views_list)) {
    const int n = std::atoi(v.c_str());
    if (n < 3) throw InputError("bench alignment: --views needs counts of at least 3, not '" + v + "'");
    view_counts.push_back(n);
  }
  if (!(distance > 0)) throw InputError("bench alignment: --distance must be > 0");
  const DenoiseMethod denoise = denoiseMethodFromString(denoise_method);
  std::printf("views denoised: %s (--denoise-method)\n", toString(denoise).c_str());
  const std::vector<BenchObject> objects = loadBenchObjects(splitList(objects_list), meshes, "bench alignment");
  PclAlignmentParameters pcl;
  // The methods set method, motion and step themselves; the rest is the align options'.
  const GlobalAlignmentParameters base = alignment.resolve();
  pcl.loop = base.loop;

  std::vector<Row> rows;
  for (const std::string& sensor : splitList(sensors)) {
    stage.sensor = sensor;
    const IncrementalRegistrationParameters registration = stage.resolve();
    // The model as `kinect3d reconstruct` builds it by default (points fusion, GP3), for this sensor.
    ModelBuilderParameters model;
    model.sampling.noise = registration.sift.noise;
    for (const int views : view_counts) {
      for (const BenchObject& object : objects) {
        for (const std::string& texture : textures) {
          if (object.name == "plain-cylinder" && texture == "textured") continue;  // it is plain
          if (object.name == "cylinder" && texture == "plain") continue;           // = the plain-cylinder
          TurntableSimulatorParams sim;
          sim.views = views;
          sim.distance = distance;
          sim.sensor = parseDepthSensorType(sensor);
          sim.plain = texture == "plain";
          BenchScan scan = simulateBenchScan(object, sim);
          denoiseBenchScan(scan, denoise, "bench alignment");
          const RegisteredScan reg = registerScan(scan, registration);
          const bool plain = texture == "plain" || object.name == "plain-cylinder";
          std::printf("%s %d views %s %s: pairwise registration %d/%d views (%.0f ms)\n", sensor.c_str(), views,
                      object.name.c_str(), texture.c_str(), reg.registered, views, reg.cpu_ms);
          std::fflush(stdout);
          for (const std::string& method : methods) {
            const MethodOutput out = runMethod(method, reg, scan.frames.size(), base, pcl);
            Row row;
            row.sensor = sensor;
            row.object = object.name;
            row.texture = plain ? "plain" : "textured";
            row.group = object.name == "plain-cylinder" ? "plain-cylinder" : row.texture;
            row.method = method;
            row.cpu_ms = out.cpu_ms;
            row.wall_ms = out.wall_ms;
            row.phase_ms = out.phase_ms;
            row.registration_cpu_ms = reg.cpu_ms;
            row.note = out.note;
            row.motion_used = out.motion_used;
            row.motion_reason = out.motion_reason;
            score(scan, reg, out, no_model ? nullptr : &model, row);
            rows.push_back(row);
            std::printf(
                "  %-20s registered %2d/%d flagged %2d silent %2d  rot med %.3f max %.3f last %.3f deg  "
                "rmse %.3f mm  %6.0f ms  %s%s%s\n",
                method.c_str(), row.registered, row.views, row.flagged, row.silent, row.rot_median, row.rot_max,
                row.last_deg, row.rmse_mm, row.cpu_ms, row.note.c_str(),
                row.motion_used.empty() ? "" : ("; motion " + row.motion_used).c_str(),
                row.motion_reason.empty() ? "" : (" (" + row.motion_reason + ")").c_str());
            if (verbose) {
              if (!row.phase_ms.empty()) {
                std::printf("    phases (wall ms):");
                for (const auto& [name, ms] : row.phase_ms) std::printf(" %s %.0f,", name.c_str(), ms);
                std::printf("\n");
              }
              for (int k = 0; k < row.views; ++k)
                std::printf("    view %2d %-12s %7.3f deg (%+.3f about the axis) %6.2f mm\n", k, row.status[k].c_str(),
                            row.rot_deg[k], row.turn_deg[k], row.trans_mm[k]);
              for (const EdgeReport& e : row.edges)
                std::printf(
                    "    edge %2d -> %2d%s %7.3f deg (%+.3f about the axis) %6.2f mm against the truth, 1-sigma %.3f "
                    "deg, "
                    "chi2 %.1f%s\n",
                    e.source, e.target, e.loop ? " loop" : "     ", e.rot_deg, e.turn_deg, e.trans_mm, e.weight_deg,
                    e.chi2, e.outlier ? " outlier" : "");
            }
            std::fflush(stdout);
          }
        }
      }
    }
  }

  std::printf(
      "\nper object (views denoised: %s; rotation errors in degrees after aligning view 0 to its true pose; ms = "
      "CPU ms of the global step)\n",
      toString(denoise).c_str());
  BenchTable detail(kRowHeader);
  for (const Row& r : rows) detail.add(rowCells(r));
  detail.print();

  // Pooled per sensor x views x object group x method.
  std::printf(
      "\npooled (views denoised: %s; textured objects; plain = untextured objects other than the plain cylinder; "
      "plain-cylinder)\n",
      toString(denoise).c_str());
  BenchTable pooled({"sensor", "views", "objects", "method", "scans", "registered", "flagged", "silent", "rot_med",
                     "rot_max", "last_max", "rmse_mean", "rmse_max", "ms_med", "ms_max"});
  nlohmann::json summary = nlohmann::json::array();
  for (const std::string& sensor : splitList(sensors)) {
    for (const int views : view_counts) {
      for (const std::string group : {"textured", "plain", "plain-cylinder"}) {
        for (const std::string& method : methods) {
          std::vector<const Row*> sel;
          for (const Row& r : rows)
            if (r.sensor == sensor && r.views == views && r.group == group && r.method == method) sel.push_back(&r);
          if (sel.empty()) continue;
          int registered = 0, flagged = 0, silent = 0, total = 0;
          std::vector<double> rot, last, rmse, ms;
          double rot_max = NAN, last_max = NAN;
          for (const Row* r : sel) {
            registered += r->registered;
            flagged += r->flagged;
            silent += r->silent;
            total += r->views;
            for (int k = 1; k < r->views; ++k)
              if (std::isfinite(r->rot_deg[k])) rot.push_back(r->rot_deg[k]);
            if (std::isfinite(r->rot_max))
              rot_max = std::isfinite(rot_max) ? std::max(rot_max, r->rot_max) : r->rot_max;
            if (std::isfinite(r->last_deg))
              last_max = std::isfinite(last_max) ? std::max(last_max, r->last_deg) : r->last_deg;
            if (std::isfinite(r->rmse_mm)) rmse.push_back(r->rmse_mm);
            ms.push_back(r->cpu_ms);
          }
          double rmse_mean = NAN;
          if (!rmse.empty()) {
            rmse_mean = 0;
            for (double v : rmse) rmse_mean += v / rmse.size();
          }
          const double rmse_max = rmse.empty() ? NAN : *std::max_element(rmse.begin(), rmse.end());
          const double ms_max = *std::max_element(ms.begin(), ms.end());
          pooled.add({sensor, std::to_string(views), group, method, std::to_string(sel.size()),
                      std::to_string(registered) + "/" + std::to_string(total), std::to_string(flagged),
                      std::to_string(silent), BenchTable::number(percentile(rot, 0.5), 3),
                      BenchTable::number(rot_max, 3), BenchTable::number(last_max, 3), BenchTable::number(rmse_mean, 3),
                      BenchTable::number(rmse_max, 3), BenchTable::number(percentile(ms, 0.5), 0),
                      BenchTable::number(ms_max, 0)});
          const auto num = jsonNumber;
          summary.push_back({{"sensor", sensor},
                             {"views", views},
                             {"objects", group},
                             {"method", method},
                             {"scans", sel.size()},
                             {"views_total", total},
                             {"registered", registered},
                             {"flagged", flagged},
                             {"silent", silent},
                             {"rotation_median_deg", num(percentile(rot, 0.5))},
                             {"rotation_max_deg", num(rot_max)},
                             {"last_view_max_deg", num(last_max)},
                             {"rmse_mean_mm", num(rmse_mean)},
                             {"rmse_max_mm", num(rmse_max)},
                             {"cpu_ms_median", percentile(ms, 0.5)},
                             {"cpu_ms_max", ms_max}});
        }
      }
    }
  }
  pooled.print();

  if (!json.empty()) {
    const auto num = jsonNumber;
    auto nums = [&](const std::vector<double>& v) {
      nlohmann::json a = nlohmann::json::array();
      for (double x : v) a.push_back(num(x));
      return a;
    };
    nlohmann::json scans = nlohmann::json::array();
    for (const Row& r : rows) {
      nlohmann::json edges = nlohmann::json::array();
      for (const EdgeReport& e : r.edges)
        edges.push_back({{"source", e.source},
                         {"target", e.target},
                         {"loop", e.loop},
                         {"rotation_error_deg", num(e.rot_deg)},
                         {"translation_error_mm", num(e.trans_mm)},
                         {"turn_error_deg", num(e.turn_deg)},
                         {"rotation_sigma_deg", num(e.weight_deg)},
                         {"chi2", num(e.chi2)},
                         {"outlier", e.outlier}});
      scans.push_back({{"sensor", r.sensor},
                       {"edges", edges},
                       {"views", r.views},
                       {"object", r.object},
                       {"texture", r.texture},
                       {"objects", r.group},
                       {"method", r.method},
                       {"registered", r.registered},
                       {"flagged", r.flagged},
                       {"silent", r.silent},
                       {"view_status", r.status},
                       {"rotation_error_deg", nums(r.rot_deg)},
                       {"translation_error_mm", nums(r.trans_mm)},
                       {"turn_error_deg", nums(r.turn_deg)},
                       {"rotation_median_deg", num(r.rot_median)},
                       {"rotation_max_deg", num(r.rot_max)},
                       {"last_view_deg", num(r.last_deg)},
                       {"last_view_mm", num(r.last_mm)},
                       {"model_views", r.model_views},
                       {"rmse_mm", num(r.rmse_mm)},
                       {"completeness", num(r.completeness)},
                       {"cpu_ms", r.cpu_ms},
                       {"wall_ms", r.wall_ms},
                       {"phase_wall_ms", r.phase_ms},
                       {"registration_cpu_ms", r.registration_cpu_ms},
                       {"status", r.note},
                       {"motion_used", r.motion_used},
                       {"motion_reason", r.motion_reason}});
    }
    nlohmann::json doc = {{"distance_m", distance},
                          {"denoise_method", toString(denoise)},
                          {"trajectory_alignment", "view 0 onto its true pose"},
                          {"silent_threshold", {{"deg", 2.0}, {"mm", 5.0}}},
                          {"model", !no_model},
                          {"scans", scans},
                          {"summary", summary}};
    writeJsonFile(json, doc, "benchmark JSON");
    std::printf("wrote %s\n", json.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("alignment", "global alignment on simulated turntable scans: ELCH, pose graph, PCL ELCH and LUM",
               runBenchAlignment);

}  // namespace kinect3d::cli
