#pragma once
// Options of the registration stage shared by `kinect3d register`, `kinect3d bench registration` and
// (by the same names) the pairwise_registration node's parameters (launch/config/pairwise_registration.yaml).
#include <string>

#include "cli/command.h"
#include "kinect3d_registration/incremental_registration.h"

namespace kinect3d::cli {

struct RegistrationOptions {
  std::string target = "model", coarse = "sift", fine = "icp-sift", metric = "point-to-plane", sensor = "kinect1";
  IncrementalRegistrationParameters parameters;

  /// with_sensor = false leaves --sensor to the caller (the bench takes a list of sensors).
  void add(po::options_description& options, bool with_sensor = true) {
    auto& p = parameters;
    if (with_sensor)
      options.add_options()("sensor", po::value(&sensor)->default_value(sensor),
                            "depth noise model for thresholds: kinect1 | kinect2");
    options.add_options()                                                                                          //
        ("target", po::value(&target)->default_value(target), "register each view against: model | previous")      //
        ("coarse", po::value(&coarse)->default_value(coarse), "coarse step: sift | fpfh | none")                   //
        ("fine", po::value(&fine)->default_value(fine), "fine step: icp-sift | icp | point-to-plane")              //
        ("metric", po::value(&metric)->default_value(metric), "icp-sift metric: point-to-plane | point-to-point")  //
        ("fpfh_fallback", po::value(&p.fpfh_fallback)->default_value(p.fpfh_fallback),
         "fall back to FPFH when SIFT finds too few inliers")                                                      //
        ("voxel_size", po::value(&p.cloud.voxel_size)->default_value(p.cloud.voxel_size), "view cloud voxel (m)")  //
        ("model_voxel_size", po::value(&p.model_voxel_size)->default_value(p.model_voxel_size),
         "combined model voxel (m)")                                                              //
        ("sift_ratio", po::value(&p.sift.ratio)->default_value(p.sift.ratio), "SIFT ratio test")  //
        ("sift_contrast_threshold", po::value(&p.sift.contrast_threshold)->default_value(p.sift.contrast_threshold),
         "SIFT contrast threshold")  //
        ("sift_min_object_size_px", po::value(&p.sift.min_object_size_px)->default_value(p.sift.min_object_size_px),
         "enlarge SIFT detection for objects smaller than this (px, 0 = never)")  //
        ("guided_matching", po::value(&p.guided_matching)->default_value(p.guided_matching),
         "second SIFT round: matches guided by the motion prediction")  //
        ("warped_matching", po::value(&p.warped_matching)->default_value(p.warped_matching),
         "second SIFT round: recent views warped to the predicted pose")  //
        ("ransac_inlier_sigmas", po::value(&p.ransac.inlier_sigmas)->default_value(p.ransac.inlier_sigmas),
         "RANSAC inlier threshold in sensor sigmas")  //
        ("min_sift_inliers", po::value(&p.min_sift_inliers)->default_value(p.min_sift_inliers),
         "fewest RANSAC inliers for the SIFT coarse step")                                                           //
        ("max_iterations", po::value(&p.icp.max_iterations)->default_value(p.icp.max_iterations), "ICP iterations")  //
        ("max_source_points", po::value(&p.icp.max_source_points)->default_value(p.icp.max_source_points),
         "ICP source points per iteration (evenly subsampled)")  //
        ("initial_feature_weight",
         po::value(&p.icp.initial_feature_weight)->default_value(p.icp.initial_feature_weight),
         "w_0 of Eq. F2")  //
        ("min_feature_weight", po::value(&p.icp.min_feature_weight)->default_value(p.icp.min_feature_weight),
         "w_min of Eq. F2")  //
        ("weight_decay_iterations",
         po::value(&p.icp.weight_decay_iterations)->default_value(p.icp.weight_decay_iterations), "k_w of Eq. F2")  //
        ("min_fitness", po::value(&p.min_fitness)->default_value(p.min_fitness), "plausibility: fewest overlap")    //
        ("max_rmse", po::value(&p.max_rmse)->default_value(p.max_rmse), "plausibility: largest RMSE (m)")           //
        ("min_constraint_ratio", po::value(&p.min_constraint_ratio)->default_value(p.min_constraint_ratio),
         "plausibility: Eq. D1 constraint")  //
        ("max_view_rotation_deg", po::value(&p.max_view_rotation_deg)->default_value(p.max_view_rotation_deg),
         "plausibility: largest turn between views");
  }

  /// Fills the enum fields from the strings; throws InputError naming a bad value.
  IncrementalRegistrationParameters resolve() const {
    IncrementalRegistrationParameters p = parameters;
    p.target = parseRegistrationTarget(target);
    p.coarse = parseCoarseMethod(coarse);
    p.fine = parseFineMethod(fine);
    p.icp_sift_metric = parseIcpMetric(metric);
    p.sift.noise = DepthNoiseModel::fromName(sensor);
    return p;
  }
};

}  // namespace kinect3d::cli
