#pragma once
// The superres stage's tunables as command-line options, one per entry of superResolutionParamTable
// (the same names as the `superres` node's parameters), shared by `kinect3d superres` and
// `kinect3d bench superres`.
#include <string>
#include <variant>

#include "cli/command.h"
#include "kinect3d_denoise/depth_super_resolution.h"

namespace kinect3d::cli {

/// One option per superResolutionParamTable entry, bound to `params` (defaults shown); `factor` only when
/// with_factor (the benchmark runs several).
inline void addSuperResolutionParamOptions(po::options_description& options, DepthSuperResolutionParams& params,
                                           bool with_factor = true) {
  for (const SuperResolutionParamRef& ref : superResolutionParamTable(params)) {
    if (!with_factor && ref.name == "factor") continue;
    std::visit(
        [&](auto* value) {
          options.add_options()(ref.name.c_str(), po::value(value)->default_value(*value), ref.doc.c_str());
        },
        ref.value);
  }
}

/// --method and addSuperResolutionParamOptions.
inline void addSuperResolutionOptions(po::options_description& options, DepthSuperResolutionParams& params,
                                      std::string& method) {
  options.add_options()("method", po::value(&method)->default_value(toString(params.method)),
                        "edge | bicubic | jbu | guided");
  addSuperResolutionParamOptions(options, params);
}

}  // namespace kinect3d::cli
