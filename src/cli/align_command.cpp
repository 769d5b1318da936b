// kinect3d align DIR --poses POSES.txt --out ALIGNED.txt: global alignment of a registered scan, the step
// after `kinect3d register`: the views of DIR whose stamps are in POSES.txt (the registered ones, view ->
// object) are the graph's nodes, the others take part as failed views. `--global posegraph` (default):
// the pose graph with the turntable model and the second chance (global_alignment.h); `elch`: the
// thesis' loop closure of Algorithm 3.1 and the distribution of its error (eqs. 3.3-3.4, 3.2.3). Writes
// the aligned poses of the views that have one (TUM) and prints what it did, with every view that is not
// registered and why; exit 0 when aligned, 3 when the poses were left as they were (and why).
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli/alignment_options.h"
#include "cli/command.h"
#include "cli/json_file.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/frame_source.h"
#include "kinect3d_capture/trajectory.h"
#include "kinect3d_registration/global_alignment.h"

namespace kinect3d::cli {
namespace {

int runAlign(int argc, char** argv) {
  std::string dir, poses_path, out, report;
  bool use_sift = true;
  AlignmentOptions alignment;
  po::options_description options("align options");
  options.add_options()("dir", po::value(&dir)->required(), "views folder (segmented, as given to register)")(
      "poses", po::value(&poses_path)->required(),
      "poses of the registered views (TUM, `kinect3d register --out`); the other views of DIR take part as "
      "failed views (posegraph gives them a second chance)")("out", po::value(&out)->required(),
                                                             "aligned poses, TUM format (view -> object)")(
      "report", po::value(&report), "JSON report (default: OUT with .json)")(
      "use-sift", po::value(&use_sift)->default_value(true), "SIFT pairs on the graph's edges (false: geometry only)");
  alignment.add(options);
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "align DIR --poses POSES.txt --out ALIGNED.txt [options]", options, pos, &vm)) return 0;
  const GlobalAlignmentParameters p = alignment.resolve();
  if (report.empty())
    report = (out.size() > 4 && out.substr(out.size() - 4) == ".txt" ? out.substr(0, out.size() - 4) : out) + ".json";

  const auto source = openFrameFolder(dir);
  const std::vector<StampedPose> registered = readTumTrajectory(poses_path);
  if (registered.empty()) throw InputError(poses_path + ": no poses");
  const PartialCloudBuilder builder;  // the clouds register built (PartialCloudParameters defaults)
  std::vector<AlignmentView> views;
  std::vector<double> stamps;
  size_t matched = 0;
  for (size_t i = 0; i < source->size(); ++i) {
    RGBDFrame frame = source->read(i);
    // The pose of this view: the one stamped like it (TUM stamps are printed with full precision).
    const StampedPose* pose = nullptr;
    for (const StampedPose& s : registered)
      if (std::abs(s.stamp - frame.stamp) < 1e-6) pose = &s;
    AlignmentView v;
    v.view_id = static_cast<uint32_t>(i);
    v.registered = pose != nullptr;  // not registered: no loop vertex; posegraph's second chance may place it
    v.pose = pose ? pose->pose.matrix() : Eigen::Matrix4d::Identity();
    ViewCloud::Ptr cloud(new ViewCloud);
    builder.compute(frame, *cloud);
    v.cloud = cloud;
    if (use_sift && frame.hasColor()) {
      auto features = std::make_shared<SiftFeatures>();
      SiftFeatureMatcher(p.sift).extract(frame, *features);
      v.features = features;
    }
    views.push_back(v);
    stamps.push_back(frame.stamp);
    matched += pose ? 1 : 0;
  }
  if (matched != registered.size()) {
    std::fprintf(stderr, "warning: %zu of the %zu poses in %s match no view of %s by stamp\n",
                 registered.size() - matched, registered.size(), poses_path.c_str(), dir.c_str());
  }
  if (matched == 0) throw InputError(poses_path + ": no pose matches a view of " + dir + " by stamp");

  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(views, result);
  std::printf("%s (%zu views, %.0f ms)\n", result.status.c_str(), views.size(), result.milliseconds);
  if (p.method == GlobalMethod::kPoseGraph) {
    std::printf("motion: %s\n", result.motion_reason.c_str());
    std::printf("phases (ms):");
    for (const auto& [name, ms] : result.phase_milliseconds) std::printf(" %s %.0f,", name.c_str(), ms);
    std::printf("\n");
  }
  nlohmann::json views_json = nlohmann::json::array();
  for (size_t k = 0; k < views.size(); ++k) {
    if (result.view_status[k] != ViewPoseStatus::kRegistered)
      std::printf("  view %u: %s\n", views[k].view_id, result.view_message[k].c_str());
    views_json.push_back(
        {{"view", views[k].view_id}, {"status", toString(result.view_status[k])}, {"message", result.view_message[k]}});
  }
  std::vector<StampedPose> aligned;
  for (size_t k = 0; k < views.size(); ++k) {
    const ViewPoseStatus st = result.view_status[k];
    if (st == ViewPoseStatus::kRegistered || st == ViewPoseStatus::kRecovered || st == ViewPoseStatus::kFromStep)
      aligned.push_back({stamps[k], Eigen::Isometry3d(result.poses[k])});
  }
  writeTumTrajectory(out, aligned, "kinect3d align: view -> object after global alignment");
  const nlohmann::json json = {{"aligned", result.aligned},
                               {"status", result.status},
                               {"start_view", result.start_view},
                               {"end_view", result.end_view},
                               {"overlap", result.loop.overlap},
                               {"sift_pairs", result.sift_inliers},
                               {"rounds", result.iterations},
                               {"converged", result.converged},
                               {"correction_deg", result.correction_deg},
                               {"milliseconds", result.milliseconds},
                               {"method", toString(p.method)},
                               {"motion", toString(result.motion_used)},
                               {"motion_reason", result.motion_reason},
                               {"edges", result.edges},
                               {"loop_edges", result.loop_edges},
                               {"outlier_edges", result.outlier_edges},
                               {"recovered_views", result.recovered_views},
                               {"views", views_json}};
  writeJsonFile(report, json, "alignment report");
  std::printf("wrote %s and %s\n", out.c_str(), report.c_str());
  return result.aligned ? 0 : 3;
}

}  // namespace

KINECT3D_COMMAND("align", "global alignment (loop closure, error distribution) of registered poses", runAlign);

}  // namespace kinect3d::cli
