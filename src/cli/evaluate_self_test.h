#pragma once
// `kinect3d evaluate --self-test` (and Table 3-1 of `kinect3d experiment`): the thesis' check of its error
// measure (3.4.2, Table 3-1). A "laser" point cloud of each object (a scanned mesh's own vertices, or dense
// area-uniform samples of a built-in's surface) is compared with a random 80 % subset of itself, displaced
// by a random rigid motion (30 degrees about a random axis, 3 cm): the model evaluation must align it back
// (RANSAC on FPFH + ICP) and report ~0. Two errors per object, the mean of the trials:
//  - subset vs cloud: the subset's points are points of the reference, so all that remains is the
//    alignment's error (target: below 0.05 x the cloud's mean point spacing);
//  - subset vs subset, the thesis' exact protocol (two independent 80 % subsets): about a fifth of the
//    points lack their twin, so the error is a fraction of the point spacing, as in Table 3-1.
#include <string>

#include <nlohmann/json.hpp>

namespace kinect3d::cli {

/// Runs the self-test on the built-in thesis objects and the meshes of `meshes_dir`, prints Table 3-1 and
/// returns it as JSON ({"rows": [...], "passed": bool}).
nlohmann::json runEvaluateSelfTest(const std::string& meshes_dir, int trials, unsigned seed,
                                   const std::string& objects = "all");

}  // namespace kinect3d::cli
