#pragma once
// The one way the CLI writes a JSON report or benchmark result: pretty-printed, and an error naming the
// file (and what it is) when it cannot be written, rather than a silently missing report; a figure that
// is not a number is null.
#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d::cli {

inline void writeJsonFile(const std::string& path, const nlohmann::json& json, const std::string& what) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the " + what);
  out << json.dump(2) << "\n";
  if (!out) throw InputError(path + ": writing the " + what + " failed");
}

/// A figure of a report: `value`, or null where it is not finite (JSON has no NaN; a missing figure).
inline nlohmann::json jsonNumber(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}

}  // namespace kinect3d::cli
