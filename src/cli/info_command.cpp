// kinect3d info PATH: what a views folder, TUM folder or bag holds.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli/command.h"
#include "kinect3d_capture/frame_source.h"
#include "kinect3d_capture/views_folder.h"
#include "ros/bag_frame_source.h"

namespace kinect3d::cli {
namespace {

std::unique_ptr<FrameSource> openAny(const std::string& path) {
  if (isBagPath(path)) return std::make_unique<BagFrameSource>(path);
  return openFrameFolder(path);
}

int runInfo(int argc, char** argv) {
  po::options_description options("info options");
  std::string path;
  size_t max_frames = 0;
  options.add_options()("path", po::value(&path)->required(), "views folder, TUM RGB-D folder or .bag")(
      "max-frames", po::value(&max_frames)->default_value(0), "read at most this many frames for statistics (0 = all)");
  po::positional_options_description pos;
  pos.add("path", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "info PATH [--max-frames N]", options, pos, &vm)) return 0;

  const auto source = openAny(path);
  const CameraIntrinsics k = source->intrinsics();
  std::printf("%s: %s\n", source->path().c_str(), source->kind().c_str());
  std::printf("  views:       %zu\n", source->size());
  std::printf("  size:        %dx%d\n", k.width, k.height);
  std::printf("  intrinsics:  fx %.2f  fy %.2f  cx %.2f  cy %.2f\n", k.fx, k.fy, k.cx, k.cy);
  if (auto* bag = dynamic_cast<BagFrameSource*>(source.get())) {
    std::printf("  topics:      %s, %s\n", bag->rgbTopic().c_str(), bag->depthTopic().c_str());
  }
  double lo = INFINITY, hi = -INFINITY, holes = 0;
  size_t n = 0, with_mask = 0, with_gt = 0;
  const size_t count = max_frames > 0 ? std::min(max_frames, source->size()) : source->size();
  for (size_t i = 0; i < count; ++i) {
    const RGBDFrame f = source->read(i);
    double a, b;
    depthRange(f.depth, &a, &b);
    if (std::isfinite(a)) lo = std::min(lo, a), hi = std::max(hi, b);
    holes += holeFraction(f.depth);
    with_mask += f.hasMask();
    with_gt += source->groundTruth(i).has_value();
    ++n;
  }
  if (n > 0 && std::isfinite(lo)) {
    std::printf("  depth range: %.3f - %.3f m\n", lo, hi);
  } else {
    std::printf("  depth range: no valid depth\n");
  }
  std::printf("  hole fraction: %.1f %% (mean over %zu frames)\n", n ? 100.0 * holes / n : 100.0, n);
  std::printf("  masks:       %zu of %zu frames\n", with_mask, n);
  std::printf("  ground truth poses: %zu of %zu frames\n", with_gt, n);
  if (const auto* views = dynamic_cast<const ViewsFolder*>(source.get())) {
    const std::string ref = views->referencePath();
    std::printf("  reference:   %s\n", ref.empty() ? "none" : ref.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_COMMAND("info", "print what a views folder, TUM folder or bag holds", runInfo);

}  // namespace kinect3d::cli
