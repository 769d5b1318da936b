#pragma once
// The planar-face figures of `evaluate --planes` and `reconstruct --planes` (planeFlatness) in their
// reports: one writer for both.
#include <nlohmann/json.hpp>

#include "cli/json_file.h"
#include "kinect3d_modeling/model_evaluation.h"

namespace kinect3d::cli {

/// {"faces": [{plane, area_m2, model_points, rms_mm, rms_to_reference_mm} per face], "rms_mm",
/// "rms_to_reference_mm"}: RMS values null where a face had too few model points to fit.
inline nlohmann::json planeFlatnessJson(const PlaneFlatness& flat) {
  nlohmann::json faces = nlohmann::json::array();
  for (const FaceFlatness& f : flat.faces) {
    faces.push_back({{"plane", {f.plane[0], f.plane[1], f.plane[2], f.plane[3]}},
                     {"area_m2", f.area_m2},
                     {"model_points", f.model_points},
                     {"rms_mm", jsonNumber(f.rms_mm)},
                     {"rms_to_reference_mm", jsonNumber(f.rms_to_reference_mm)}});
  }
  return {{"faces", faces},
          {"rms_mm", jsonNumber(flat.rms_mm)},
          {"rms_to_reference_mm", jsonNumber(flat.rms_to_reference_mm)}};
}

}  // namespace kinect3d::cli
