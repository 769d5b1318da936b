#pragma once
// The denoise stage's tunables as command-line options, one per entry of denoiseParamTable (the
// same names as the `denoise` node's parameters), shared by `kinect3d denoise` and others that run
// the stage.
#include <string>
#include <variant>

#include "cli/command.h"
#include "kinect3d_denoise/depth_denoiser.h"

namespace kinect3d::cli {

/// Adds --method and one option per denoiseParamTable entry, bound to `params` (defaults shown).
inline void addDenoiseOptions(po::options_description& options, DepthDenoiserParams& params, std::string& method) {
  options.add_options()("method", po::value(&method)->default_value(toString(params.method)),
                        "trilateral | jbf | guided | bicubic | median | none");
  for (const DenoiseParamRef& ref : denoiseParamTable(params)) {
    std::visit(
        [&](auto* value) {
          options.add_options()(ref.name.c_str(), po::value(value)->default_value(*value), ref.doc.c_str());
        },
        ref.value);
  }
}

/// --denoise-method: the denoise stage a command runs on every view before registration. Its default is the
/// stage's (DepthDenoiserParams::method, the thesis' trilateral filter), so `kinect3d reconstruct` and the
/// benchmarks that measure what it does start from the same views.
inline void addDenoiseMethodOption(po::options_description& options, std::string& method) {
  options.add_options()("denoise-method", po::value(&method)->default_value(toString(DepthDenoiserParams().method)),
                        "depth denoising before registration: trilateral (thesis ch. 4), jbf, guided, bicubic, "
                        "median, none");
}

}  // namespace kinect3d::cli
