// kinect3d register DIR --out POSES.txt: pairwise registration (thesis 3.2.2) of every view of a
// views folder in order, view 0 defining the `object` frame. Writes the poses of the registered views
// (TUM format, view -> object; failed views are listed in a comment and left out) and a JSON report
// with one entry per view (matches, inliers, iterations, fitness, RMSE, ms, status).
#include <cstdio>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/json_file.h"
#include "cli/registration_options.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/frame_source.h"
#include "kinect3d_capture/trajectory.h"
#include "kinect3d_registration/incremental_registration.h"

namespace kinect3d::cli {
namespace {

nlohmann::json pairJson(const RegisteredViewResult& v) {
  const PairwiseResult& r = v.result;
  nlohmann::json transform = nlohmann::json::array();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) transform.push_back(r.transform(i, j));
  return {{"source_view", r.source_view},
          {"target_view", r.target_view},
          {"target_is_model", r.target_is_model},
          {"coarse_method", r.coarse_method},
          {"sift_matches", r.sift_matches},
          {"ransac_inliers", r.ransac_inliers},
          {"feature_pairs", r.feature_pairs},
          {"feature_inliers", r.feature_inliers},
          {"icp_iterations", r.icp_iterations},
          {"fitness", r.fitness},
          {"rmse", r.rmse},
          {"constraint", r.constraint_ratio},
          {"converged", r.converged},
          {"success", r.success},
          {"status", r.status},
          {"milliseconds", r.milliseconds},
          {"cloud_points", v.cloud ? v.cloud->size() : 0},
          {"transform", transform}};
}

int runRegister(int argc, char** argv) {
  std::string dir, out, report;
  RegistrationOptions reg;
  po::options_description options("register options");
  options.add_options()("dir", po::value(&dir)->required(), "views folder (or TUM folder)")               //
      ("out", po::value(&out)->required(), "poses of the registered views, TUM format (view -> object)")  //
      ("report", po::value(&report), "JSON report, one entry per view (default: OUT with .json)");
  reg.add(options);
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "register DIR --out POSES.txt [--target model|previous] [--coarse sift|fpfh|none] "
                    "[--fine icp-sift|icp|point-to-plane]",
                    options, pos, &vm))
    return 0;
  if (report.empty())
    report = (out.size() > 4 && out.substr(out.size() - 4) == ".txt" ? out.substr(0, out.size() - 4) : out) + ".json";
  const IncrementalRegistrationParameters parameters = reg.resolve();

  const auto source = openFrameFolder(dir);
  IncrementalRegistration registration(parameters);
  std::vector<StampedPose> poses;
  std::string failed;
  nlohmann::json pairs = nlohmann::json::array();
  bool warned_mask = false;
  for (size_t i = 0; i < source->size(); ++i) {
    RGBDFrame frame = source->read(i);
    frame.view_id = static_cast<uint32_t>(i);
    if (!frame.hasMask() && !warned_mask) {
      std::cerr << "kinect3d register: warning: " << dir
                << " has no masks: registering whole frames (run kinect3d segment first)\n";
      warned_mask = true;
    }
    RegisteredViewResult view;
    registration.addView(frame, view);
    const PairwiseResult& r = view.result;
    std::printf("view %3zu  %-5s %4d matches %4d inliers %2d it  fitness %.2f  rmse %.2f mm  %6.1f ms  %s\n", i,
                r.coarse_method.c_str(), r.sift_matches, r.ransac_inliers, r.icp_iterations, r.fitness, r.rmse * 1e3,
                r.milliseconds, r.status.c_str());
    pairs.push_back(pairJson(view));
    if (r.success) {
      StampedPose p;
      p.stamp = frame.stamp;
      p.pose = Eigen::Isometry3d(view.pose);
      poses.push_back(p);
    } else {
      failed += (failed.empty() ? "" : " ") + std::to_string(i);
    }
  }
  writeTumTrajectory(out, poses,
                     "kinect3d register " + dir + ": view -> object (view 0)" +
                         (failed.empty() ? std::string() : "; failed views, not listed: " + failed));
  nlohmann::json doc = {
      {"dir", dir},           {"target", reg.target}, {"coarse", reg.coarse},    {"fine", reg.fine},
      {"metric", reg.metric}, {"sensor", reg.sensor}, {"views", source->size()}, {"registered", poses.size()},
      {"pairs", pairs}};
  writeJsonFile(report, doc, "registration report");
  std::printf("registered %zu of %zu views; wrote %s and %s\n", poses.size(), source->size(), out.c_str(),
              report.c_str());
  return poses.size() == source->size() ? 0 : 3;
}

}  // namespace

KINECT3D_COMMAND("register", "pairwise registration of a views folder's views (SIFT + RANSAC, ICP with SIFT term)",
                 runRegister);

}  // namespace kinect3d::cli
