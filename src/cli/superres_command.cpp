// kinect3d superres: super-resolve one depth image guided by its high-resolution colour image (thesis
// ch. 5, kinect3d_denoise/depth_super_resolution.h) and write it in the input's bit depth.
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "cli/superres_options.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_denoise/depth_super_resolution.h"

namespace kinect3d::cli {
namespace {

int runSuperres(int argc, char** argv) {
  po::options_description options("superres options");
  std::string rgb_path, depth_path, out_path, edges_path, method;
  double units_per_metre = 1000.0;
  DepthSuperResolutionParams params;
  options.add_options()("rgb", po::value(&rgb_path)->required(),
                        "colour image (8-bit) at the output resolution (factor x the depth's size), or at the "
                        "depth's size (then upsampled bicubic and used as the guide)")(
      "depth", po::value(&depth_path)->required(),
      "low-resolution depth: 16-bit (mm, or see --depth_units_per_metre), 8-bit grey levels (Middlebury) or 32-bit "
      "float metres; 0 / NaN = hole")("out", po::value(&out_path)->required(),
                                      "super-resolved depth, written in the input's bit depth")(
      "edges", po::value(&edges_path), "also write the clean depth edges E of the input (8-bit PNG)")(
      "depth_units_per_metre", po::value(&units_per_metre)->default_value(1000.0), "16-bit depth units (5000 for TUM)");
  addSuperResolutionOptions(options, params, method);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "superres --rgb COLOR_HR.png --depth DEPTH_LR.png --out OUT.png [--factor 2|4] "
                    "[--method edge|bicubic|jbu|guided]",
                    options, pos, &vm))
    return 0;
  params.method = superResolutionMethodFromString(method);

  cv::Mat rgb = readColorImage(rgb_path);
  const cv::Mat raw = readSingleChannelImage(depth_path);
  DepthEdgeParams edge_params;
  const cv::Mat depth = depthFromStored(raw, units_per_metre, depth_path);
  // 8-bit files hold grey levels (Middlebury), already quantisation steps.
  if (raw.depth() == CV_8U) edge_params.depth_units = DepthUnits::kQuantisationSteps;
  const cv::Size out_size(depth.cols * params.factor, depth.rows * params.factor);
  if (rgb.size() == depth.size() && params.factor != 1) {
    cv::Mat upsampled;
    cv::resize(rgb, upsampled, out_size, 0, 0, cv::INTER_CUBIC);
    rgb = upsampled;
  }
  if (rgb.size() != out_size) {
    throw InputError(rgb_path + ": colour is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                     ", expected the depth's size or factor " + std::to_string(params.factor) + " x it (" +
                     std::to_string(out_size.width) + "x" + std::to_string(out_size.height) + ")");
  }
  const cv::Mat edges = superResolutionEdges(rgb, depth, edge_params);
  cv::Mat out;
  DepthSuperResolution(params).compute(rgb, depth, edges, out);

  writeImage(out_path, depthToStored(out, raw.depth(), units_per_metre));
  std::printf("%s: %dx%d -> %dx%d, %s x%d, %.1f %% holes\n", out_path.c_str(), depth.cols, depth.rows, out.cols,
              out.rows, toString(params.method).c_str(), params.factor, 100.0 * holeFraction(out));
  if (!edges_path.empty()) writeImage(edges_path, edges);
  return 0;
}

}  // namespace

KINECT3D_COMMAND("superres", "super-resolve one depth image guided by colour (thesis ch. 5 or a baseline)",
                 runSuperres);

}  // namespace kinect3d::cli
