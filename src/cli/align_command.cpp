// kinect3d align DIR --poses POSES.txt --out ALIGNED.txt: global alignment (thesis 3.2.3) of a
// registered scan, the step after `kinect3d register`: the views of DIR whose stamps are in POSES.txt
// (the registered ones, view -> object) are the loop vertices; the loop closure of Algorithm 3.1 is
// detected, registered and its error distributed (eqs. 3.3-3.4). Writes the aligned poses (TUM) and
// prints what it did; exit 0 when aligned, 3 when the poses were left as they were (and why).
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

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
  GlobalAlignmentParameters p;
  po::options_description options("align options");
  options.add_options()("dir", po::value(&dir)->required(), "views folder (segmented, as given to register)")(
      "poses", po::value(&poses_path)->required(), "poses of the registered views (TUM, `kinect3d register --out`)")(
      "out", po::value(&out)->required(), "aligned poses, TUM format (view -> object)")(
      "report", po::value(&report), "JSON report (default: OUT with .json)")(
      "use-sift", po::value(&use_sift)->default_value(true), "SIFT pairs on the loop edge (false: geometry only)")(
      "overlap-distance", po::value(&p.loop.overlap_distance)->default_value(p.loop.overlap_distance),
      "m: a point overlaps a view with a point this close")(
      "min-overlap", po::value(&p.loop.min_overlap)->default_value(p.loop.min_overlap), "threshold of Algorithm 3.1")(
      "min-loop-fraction", po::value(&p.loop.min_loop_fraction)->default_value(p.loop.min_loop_fraction),
      "the loop pair spans at least this fraction of the views")(
      "max-iterations", po::value(&p.max_iterations)->default_value(p.max_iterations),
      "rounds of loop registration and distribution")(
      "max-correction-deg", po::value(&p.max_correction_deg)->default_value(p.max_correction_deg),
      "a larger loop correction is a wrong loop match: poses kept");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "align DIR --poses POSES.txt --out ALIGNED.txt [options]", options, pos, &vm)) return 0;
  if (report.empty())
    report = (out.size() > 4 && out.substr(out.size() - 4) == ".txt" ? out.substr(0, out.size() - 4) : out) + ".json";

  const auto source = openFrameFolder(dir);
  const std::vector<StampedPose> registered = readTumTrajectory(poses_path);
  if (registered.empty()) throw InputError(poses_path + ": no poses");
  const PartialCloudBuilder builder;  // the clouds register built (PartialCloudParameters defaults)
  std::vector<AlignmentView> views;
  std::vector<double> stamps;
  for (size_t i = 0; i < source->size(); ++i) {
    RGBDFrame frame = source->read(i);
    // The pose of this view: the one stamped like it (TUM stamps are printed with full precision).
    const StampedPose* pose = nullptr;
    for (const StampedPose& s : registered)
      if (std::abs(s.stamp - frame.stamp) < 1e-6) pose = &s;
    if (!pose) continue;  // not registered: no loop vertex, no output pose
    AlignmentView v;
    v.view_id = static_cast<uint32_t>(i);
    v.pose = pose->pose.matrix();
    ViewCloud::Ptr cloud(new ViewCloud);
    builder.compute(frame, *cloud);
    v.cloud = cloud;
    if (use_sift && frame.hasColor()) {
      auto features = std::make_shared<SiftFeatures>();
      SiftFeatureMatcher(p.sift).extract(frame, *features);
      v.features = features;
    }
    views.push_back(v);
    stamps.push_back(pose->stamp);
  }
  if (views.size() != registered.size()) {
    std::fprintf(stderr, "warning: %zu of the %zu poses in %s match no view of %s by stamp\n",
                 registered.size() - views.size(), registered.size(), poses_path.c_str(), dir.c_str());
  }
  if (views.empty()) throw InputError(poses_path + ": no pose matches a view of " + dir + " by stamp");

  GlobalAlignmentResult result;
  GlobalAlignment(p).compute(views, result);
  std::printf("%s (%zu views, %.0f ms)\n", result.status.c_str(), views.size(), result.milliseconds);
  std::vector<StampedPose> aligned;
  for (size_t k = 0; k < views.size(); ++k) aligned.push_back({stamps[k], Eigen::Isometry3d(result.poses[k])});
  writeTumTrajectory(out, aligned, "kinect3d align: view -> object after global alignment");
  const nlohmann::json json = {
      {"aligned", result.aligned},          {"status", result.status},        {"start_view", result.start_view},
      {"end_view", result.end_view},        {"overlap", result.loop.overlap}, {"sift_pairs", result.sift_inliers},
      {"rounds", result.iterations},        {"converged", result.converged},  {"correction_deg", result.correction_deg},
      {"milliseconds", result.milliseconds}};
  writeJsonFile(report, json, "alignment report");
  std::printf("wrote %s and %s\n", out.c_str(), report.c_str());
  return result.aligned ? 0 : 3;
}

}  // namespace

KINECT3D_COMMAND("align", "global alignment (loop closure, error distribution) of registered poses", runAlign);

}  // namespace kinect3d::cli
