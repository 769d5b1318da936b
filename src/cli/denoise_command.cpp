// kinect3d denoise: fill the holes of one depth image (thesis ch. 4, or a baseline) and write it
// in the input's bit depth.
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>

#include "cli/command.h"
#include "cli/denoise_options.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_denoise/depth_denoiser.h"

namespace kinect3d::cli {
namespace {

int runDenoise(int argc, char** argv) {
  po::options_description options("denoise options");
  std::string rgb_path, depth_path, out_path, mask_path, edges_path, method;
  double units_per_metre = 1000.0;
  DepthDenoiserParams params;
  options.add_options()("rgb", po::value(&rgb_path)->required(), "colour image (8-bit)")(
      "depth", po::value(&depth_path)->required(),
      "depth image: 16-bit (mm, or see --depth_units_per_metre), 8-bit grey levels (Middlebury) or 32-bit float "
      "metres")("out", po::value(&out_path)->required(), "filled depth, written in the input's bit depth")(
      "mask", po::value(&mask_path), "object mask (8-bit, non-zero = object): fill inside it, output masked")(
      "edges", po::value(&edges_path), "also write the clean depth edge image E (8-bit PNG)")(
      "depth_units_per_metre", po::value(&units_per_metre)->default_value(1000.0), "16-bit depth units (5000 for TUM)");
  addDenoiseOptions(options, params, method);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "denoise --rgb COLOR.png --depth DEPTH.png --out OUT.png [--method M] [--mask MASK.png] "
                    "[--edges EDGES.png]",
                    options, pos, &vm))
    return 0;
  params.method = denoiseMethodFromString(method);

  const cv::Mat rgb = readColorImage(rgb_path);
  const cv::Mat raw = readSingleChannelImage(depth_path);
  const cv::Mat depth = depthFromStored(raw, units_per_metre, depth_path);
  // 8-bit files hold grey levels (Middlebury), already quantisation steps.
  if (raw.depth() == CV_8U) params.edges.depth_units = DepthUnits::kQuantisationSteps;
  if (rgb.size() != depth.size()) throw InputError(rgb_path + ": size differs from " + depth_path);
  cv::Mat mask;
  if (!mask_path.empty()) {
    const cv::Mat m = readSingleChannelImage(mask_path);
    if (m.size() != depth.size()) throw InputError(mask_path + ": size differs from " + depth_path);
    mask = m > 0;
  }
  cv::Mat out, edges;
  DepthDenoiser(params).compute(rgb, depth, mask, out, edges_path.empty() ? nullptr : &edges);

  writeImage(out_path, depthToStored(out, raw.depth(), units_per_metre));
  std::printf("%s: %s, %.1f %% holes in, %.1f %% out\n", out_path.c_str(), toString(params.method).c_str(),
              100.0 * holeFraction(depth), 100.0 * holeFraction(out));
  if (!edges_path.empty()) writeImage(edges_path, edges);
  return 0;
}

}  // namespace

KINECT3D_COMMAND("denoise", "fill and denoise one depth image (thesis ch. 4 or a baseline)", runDenoise);

}  // namespace kinect3d::cli
