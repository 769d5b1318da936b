// kinect3d bench registration: pairwise registration (thesis 3.2.2) on simulated turntable scans
// (kinect3d_capture/turntable_simulator.h) with exact ground truth, no global alignment. For each
// sensor, view count and object, every method registers each view to the scan so far and is scored
// per consecutive pair against the ground-truth relative pose:
//   ours      SIFT + RANSAC coarse, ICP with the SIFT term, against the combined model (the stage's default)
//   icp       plain point-to-point ICP (PCL IterativeClosestPoint) from identity, view k to view k-1
//   fpfh+icp  the stage with --coarse fpfh --fine icp (geometry only)
//   open3d    Open3D RANSAC on FPFH matches + coloured ICP (Park et al. 2017), view k to view k-1
// Rotation error: angle of T_gt^-1 T_est of each pair; translation error: how far apart the two put
// the view's object centroid (mm) -- at the camera origin a 0.1 deg error alone reads 1.4 mm at 0.8 m.
// A pair is registered when it is within 2 deg and 5 mm and (ours, fpfh+icp) reported successful;
// "flagged" counts pairs ours reported as failed, "silent" pairs it reported successful but wrong.
// Drift: error of the last view's pose in the object frame. Times are CPU milliseconds per pair of
// this process (unaffected by other jobs on the machine; includes building the view's cloud), with
// the ratio to plain ICP measured in the same run. The mask is the simulator's ground-truth mask:
// this measures registration, not segmentation. Every method sees the views denoised as `kinect3d
// reconstruct` denoises them (--denoise-method, by default the stage's trilateral filter; none: as simulated).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/registration/icp.h>
#include <nlohmann/json.hpp>

#include "cli/bench.h"
#include "cli/bench_turntable.h"
#include "cli/denoise_options.h"
#include "cli/json_file.h"
#include "cli/pose_error.h"
#include "cli/registration_options.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/incremental_registration.h"
#ifdef KINECT3D_HAVE_OPEN3D
#include "cli/open3d_registration_baseline.h"
#endif

namespace kinect3d::cli {
namespace {

struct Scan {
  std::vector<RGBDFrame> frames;
  std::vector<Eigen::Matrix4d> truth;      ///< view -> object
  std::vector<ViewCloud::Ptr> clouds;      ///< the view clouds for the baselines
  std::vector<Eigen::Vector3d> centroids;  ///< of each view's cloud, view frame
  std::vector<double> cloud_ms;            ///< CPU ms to build each cloud
};

struct MethodRun {
  std::vector<Eigen::Matrix4d> poses;  ///< view -> object estimates
  std::vector<char> reported;          ///< the method's own success flag per view (1 when it has none)
  std::vector<double> ms;              ///< CPU ms per view (view 0 included for ours)
};

struct Row {
  std::string sensor, object, method;
  int views = 0;
  std::vector<double> rot, trans_mm, ms;
  std::vector<char> correct, reported;
  double drift_rot = NAN, drift_mm = NAN;
};

MethodRun runOurs(const Scan& scan, const IncrementalRegistrationParameters& p, bool verbose) {
  MethodRun run;
  IncrementalRegistration registration(p);
  for (const RGBDFrame& frame : scan.frames) {
    RegisteredViewResult v;
    const double t0 = cpuMilliseconds();
    registration.addView(frame, v);
    run.ms.push_back(cpuMilliseconds() - t0);
    run.poses.push_back(v.pose);
    run.reported.push_back(v.result.success);
    if (verbose) {
      // The view's pose error in the object frame (ground truth), next to what the stage reported.
      const size_t k = run.poses.size() - 1;
      const PoseError error = poseError(v.pose, scan.truth[0].inverse() * scan.truth[k], scan.centroids[k]);
      const double deg = error.rotation_deg, mm = error.translation_mm;
      // The pair's rotation error split into its part about the turntable axis (the axis of the true
      // motion; what symmetric objects leave to texture) and the rest.
      double axial = 0.0, off_axis = 0.0;
      if (k > 0) {
        const Eigen::Matrix4d gt_rel = scan.truth[k - 1].inverse() * scan.truth[k];
        const Eigen::Matrix4d est_rel = run.poses[k - 1].inverse() * run.poses[k];
        const Eigen::AngleAxisd e(Eigen::Matrix3d((gt_rel.inverse() * est_rel).topLeftCorner<3, 3>()));
        const Eigen::Vector3d axis = Eigen::AngleAxisd(Eigen::Matrix3d(gt_rel.topLeftCorner<3, 3>())).axis();
        const Eigen::Vector3d omega = e.angle() * e.axis() * 180.0 / M_PI;
        axial = omega.dot(axis);
        off_axis = (omega - axial * axis).norm();
      }
      const PairwiseResult& r = v.result;
      std::printf(
          "  view %2zu -> %2u  %-6s sift %3d ransac %3d pairs %3d/%3d  fit %.2f rmse %.1f mm  constr %.3f  it %2d  "
          "%5.1f ms  err %.2f deg %.1f mm  pair axial %+.3f other %.3f deg  %s\n",
          k, r.target_view, r.coarse_method.c_str(), r.sift_matches, r.ransac_inliers, r.feature_inliers,
          r.feature_pairs, r.fitness, r.rmse * 1e3, r.constraint_ratio, r.icp_iterations, run.ms.back(), deg, mm, axial,
          off_axis, r.status.c_str());
    }
  }
  return run;
}

/// Pairwise methods: view k registered to view k-1, poses chained.
MethodRun runPairwise(const Scan& scan,
                      const std::function<Eigen::Matrix4d(const ViewCloud&, const ViewCloud&)>& register_pair) {
  MethodRun run;
  run.poses.push_back(Eigen::Matrix4d::Identity());
  run.reported.push_back(1);
  run.ms.push_back(scan.cloud_ms[0]);
  for (size_t k = 1; k < scan.frames.size(); ++k) {
    const double t0 = cpuMilliseconds();
    const Eigen::Matrix4d relative = register_pair(*scan.clouds[k], *scan.clouds[k - 1]);
    run.ms.push_back(cpuMilliseconds() - t0 + scan.cloud_ms[k]);
    run.poses.push_back(run.poses.back() * relative);
    run.reported.push_back(1);
  }
  return run;
}

Eigen::Matrix4d plainIcp(const ViewCloud& source, const ViewCloud& target) {
  pcl::IterativeClosestPoint<ViewPoint, ViewPoint> icp;
  icp.setInputSource(source.makeShared());
  icp.setInputTarget(target.makeShared());
  icp.setMaxCorrespondenceDistance(0.03);
  icp.setMaximumIterations(50);
  icp.setTransformationEpsilon(1e-10);
  icp.setEuclideanFitnessEpsilon(1e-10);
  ViewCloud aligned;
  icp.align(aligned);
  return icp.getFinalTransformation().cast<double>();
}

Row score(const std::string& sensor, const std::string& object, const std::string& method, const Scan& scan,
          const MethodRun& run) {
  Row row{sensor, object, method, static_cast<int>(scan.frames.size())};
  for (size_t k = 1; k < scan.frames.size(); ++k) {
    const Eigen::Matrix4d est = run.poses[k - 1].inverse() * run.poses[k];
    const Eigen::Matrix4d gt = scan.truth[k - 1].inverse() * scan.truth[k];
    const PoseError error = poseError(est, gt, scan.centroids[k]);
    const double deg = error.rotation_deg, mm = error.translation_mm;
    row.rot.push_back(deg);
    row.trans_mm.push_back(mm);
    row.ms.push_back(run.ms[k]);
    row.reported.push_back(run.reported[k] && run.reported[k - 1]);
    row.correct.push_back(deg < 2.0 && mm < 5.0);
  }
  const PoseError drift = poseError(run.poses.back(), scan.truth.back(), scan.centroids.back());
  row.drift_rot = drift.rotation_deg;
  row.drift_mm = drift.translation_mm;
  return row;
}

struct Summary {
  double success = 0, rot_med = 0, rot_95 = 0, trans_med = 0, trans_95 = 0, ms = 0;
  int flagged = 0, silent = 0, pairs = 0;
};

Summary summarise(const std::vector<const Row*>& rows) {
  Summary s;
  std::vector<double> rot, trans, ms;
  int ok = 0;
  for (const Row* r : rows) {
    rot.insert(rot.end(), r->rot.begin(), r->rot.end());
    trans.insert(trans.end(), r->trans_mm.begin(), r->trans_mm.end());
    ms.insert(ms.end(), r->ms.begin(), r->ms.end());
    for (size_t i = 0; i < r->rot.size(); ++i) {
      ok += r->correct[i] && r->reported[i];
      s.flagged += !r->reported[i];
      s.silent += r->reported[i] && !r->correct[i];
    }
  }
  s.pairs = static_cast<int>(rot.size());
  s.success = s.pairs ? 100.0 * ok / s.pairs : 0.0;
  s.rot_med = percentile(rot, 0.5);
  s.rot_95 = percentile(rot, 0.95);
  s.trans_med = percentile(trans, 0.5);
  s.trans_95 = percentile(trans, 0.95);
  s.ms = percentile(ms, 0.5);
  return s;
}

int runBenchRegistration(int argc, char** argv) {
  std::string meshes = "../shared/data/meshes", views_list = "15,30,45,60,75", sensors = "kinect1,kinect2",
              objects_list = "box,mug,cylinder,plain-cylinder,bunny", methods_list = "ours,icp,fpfh+icp,open3d", json;
  std::string denoise_method;
  double distance = 0.8;
  bool verbose = false;
  po::options_description options("bench registration options");
  options.add_options()("meshes", po::value(&meshes)->default_value(meshes),
                        "the shared meshes (bunny, dragon, linemod/obj_*.ply); skipped when absent")              //
      ("views", po::value(&views_list)->default_value(views_list), "views per 360 degree scan, comma-separated")  //
      ("sensor", po::value(&sensors)->default_value(sensors), "kinect1,kinect2")                                  //
      ("objects", po::value(&objects_list)->default_value(objects_list),
       "built-ins (box, mug, cylinder, plain-cylinder), shared meshes (bunny, dragon, obj_000001, ...), "
       "meshes (every shared mesh), all")                                                             //
      ("methods", po::value(&methods_list)->default_value(methods_list), "ours,icp,fpfh+icp,open3d")  //
      ("distance", po::value(&distance)->default_value(distance), "camera to turntable axis (m)")     //
      ("verbose", po::bool_switch(&verbose),
       "print every view of ours and fpfh+icp: coarse step, fit, error, status")  //
      ("json", po::value(&json), "write the results here");
  addDenoiseMethodOption(options, denoise_method);
  // The stage's options (as `kinect3d register` and the node take them) configure `ours`.
  RegistrationOptions stage;
  po::options_description stage_options("ours: registration stage options");
  stage.add(stage_options, /*with_sensor=*/false);
  options.add(stage_options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "bench registration [--meshes DIR] [--views 15,30,45,60,75] [--sensor kinect1,kinect2] "
                    "[--denoise-method trilateral|none|...] [--json OUT]",
                    options, pos, &vm))
    return 0;
  const std::vector<std::string> methods = splitList(methods_list);
  const DenoiseMethod denoise = denoiseMethodFromString(denoise_method);
  std::printf("views denoised: %s (--denoise-method)\n", toString(denoise).c_str());
  auto wants = [&](const std::string& m) { return std::find(methods.begin(), methods.end(), m) != methods.end(); };
#ifndef KINECT3D_HAVE_OPEN3D
  if (wants("open3d")) std::fprintf(stderr, "bench registration: built without Open3D, skipping the open3d method\n");
#endif

  const std::vector<BenchObject> objects = loadBenchObjects(splitList(objects_list), meshes, "bench registration");

  std::vector<Row> rows;
  PartialCloudBuilder builder;
  for (const std::string& sensor : splitList(sensors)) {
    stage.sensor = sensor;
    const IncrementalRegistrationParameters ours = stage.resolve();
    IncrementalRegistrationParameters fpfh_icp = ours;
    fpfh_icp.coarse = CoarseMethod::kFpfh;
    fpfh_icp.fine = FineMethod::kIcp;
    for (const std::string& views_text : splitList(views_list)) {
      const int views = std::stoi(views_text);
      for (const BenchObject& object : objects) {
        TurntableSimulatorParams sim;
        sim.views = views;
        sim.distance = distance;
        sim.sensor = parseDepthSensorType(sensor);
        BenchScan simulated = simulateBenchScan(object, sim);
        denoiseBenchScan(simulated, denoise, "bench registration");
        Scan scan;
        scan.truth = simulated.truth;
        for (RGBDFrame& frame : simulated.frames) {
          const double t0 = cpuMilliseconds();
          auto cloud = pcl::make_shared<ViewCloud>();
          builder.compute(frame, *cloud);
          scan.cloud_ms.push_back(cpuMilliseconds() - t0);
          Eigen::Vector3d c = Eigen::Vector3d::Zero();
          for (const auto& p : *cloud) c += p.getVector3fMap().cast<double>();
          scan.centroids.push_back(cloud->empty() ? c : Eigen::Vector3d(c / cloud->size()));
          scan.clouds.push_back(cloud);
          scan.frames.push_back(std::move(frame));
        }
        auto add = [&](const std::string& method, const MethodRun& run) {
          rows.push_back(score(sensor, object.name, method, scan, run));
          const Summary s = summarise({&rows.back()});
          std::printf(
              "%-8s %-15s %3d views %-9s  %5.1f%% ok  rot %.3f/%.3f deg  trans %.2f/%.2f mm  drift %.2f deg "
              "%.1f mm  %6.1f ms  flagged %d silent %d\n",
              sensor.c_str(), object.name.c_str(), views, method.c_str(), s.success, s.rot_med, s.rot_95, s.trans_med,
              s.trans_95, rows.back().drift_rot, rows.back().drift_mm, s.ms, s.flagged, s.silent);
          std::fflush(stdout);
        };
        if (wants("ours")) add("ours", runOurs(scan, ours, verbose));
        if (wants("icp")) add("icp", runPairwise(scan, plainIcp));
        if (wants("fpfh+icp")) add("fpfh+icp", runOurs(scan, fpfh_icp, verbose));
#ifdef KINECT3D_HAVE_OPEN3D
        if (wants("open3d")) {
          add("open3d", runPairwise(scan, [](const ViewCloud& s, const ViewCloud& t) {
                return open3dRansacColoredIcp(s, t, 0.005).transform;
              }));
        }
#endif
      }
    }
  }

  // Summary over the textured objects (the plain cylinder is the fallback case, listed on its own).
  std::printf("\nsummary (views denoised: %s; textured objects; plain-cylinder separately)\n",
              toString(denoise).c_str());
  std::printf("%-8s %5s %-9s %-15s %7s %9s %9s %9s %9s %9s %9s %8s %7s %7s\n", "sensor", "views", "method", "objects",
              "ok%", "rot_med", "rot_p95", "t_med_mm", "t_p95_mm", "drift_deg", "drift_mm", "ms/pair", "x_icp",
              "silent");
  nlohmann::json summary = nlohmann::json::array();
  for (const std::string& sensor : splitList(sensors)) {
    for (const std::string& views_text : splitList(views_list)) {
      const int views = std::stoi(views_text);
      for (const bool plain : {false, true}) {
        double icp_ms = NAN;
        for (const std::string& method :
             {std::string("icp"), std::string("ours"), std::string("fpfh+icp"), std::string("open3d")}) {
          std::vector<const Row*> sel;
          double drift_rot = 0, drift_mm = 0;
          for (const Row& r : rows) {
            if (r.sensor != sensor || r.views != views || r.method != method) continue;
            if ((r.object == "plain-cylinder") != plain) continue;
            sel.push_back(&r);
            drift_rot += r.drift_rot;
            drift_mm += r.drift_mm;
          }
          if (sel.empty()) continue;
          drift_rot /= sel.size();
          drift_mm /= sel.size();
          const Summary s = summarise(sel);
          if (method == "icp") icp_ms = s.ms;
          std::printf("%-8s %5d %-9s %-15s %7.1f %9.3f %9.3f %9.2f %9.2f %9.2f %9.1f %8.1f %7.2f %7d\n", sensor.c_str(),
                      views, method.c_str(), plain ? "plain-cylinder" : "textured", s.success, s.rot_med, s.rot_95,
                      s.trans_med, s.trans_95, drift_rot, drift_mm, s.ms, s.ms / icp_ms, s.silent);
          summary.push_back({{"sensor", sensor},
                             {"views", views},
                             {"method", method},
                             {"objects", plain ? "plain-cylinder" : "textured"},
                             {"pairs", s.pairs},
                             {"success_percent", s.success},
                             {"rotation_median_deg", s.rot_med},
                             {"rotation_p95_deg", s.rot_95},
                             {"translation_median_mm", s.trans_med},
                             {"translation_p95_mm", s.trans_95},
                             {"mean_last_view_drift_deg", drift_rot},
                             {"mean_last_view_drift_mm", drift_mm},
                             {"cpu_ms_per_pair_median", s.ms},
                             {"ratio_to_icp_ms", s.ms / icp_ms},
                             {"flagged", s.flagged},
                             {"silent_wrong", s.silent}});
        }
      }
    }
  }
  if (!json.empty()) {
    nlohmann::json doc;
    doc["summary"] = summary;
    nlohmann::json detail = nlohmann::json::array();
    for (const Row& r : rows) {
      detail.push_back({{"sensor", r.sensor},
                        {"object", r.object},
                        {"views", r.views},
                        {"method", r.method},
                        {"rotation_deg", r.rot},
                        {"translation_mm", r.trans_mm},
                        {"cpu_ms", r.ms},
                        {"reported_success", std::vector<int>(r.reported.begin(), r.reported.end())},
                        {"drift_deg", r.drift_rot},
                        {"drift_mm", r.drift_mm}});
    }
    doc["scans"] = detail;
    doc["distance_m"] = distance;
    doc["denoise_method"] = toString(denoise);
    writeJsonFile(json, doc, "benchmark JSON");
    std::printf("wrote %s\n", json.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("registration", "pairwise registration on simulated turntable scans vs ICP, FPFH+ICP, Open3D",
               runBenchRegistration);

}  // namespace kinect3d::cli
