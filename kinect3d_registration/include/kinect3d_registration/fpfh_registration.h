#pragma once
// Geometry-only coarse registration, the fallback of the SIFT path (thesis 3.2.2.1) for views
// without colour or texture: FPFH features (Rusu 2009) and sample-consensus with prerejection
// (Buch 2013), both from PCL.
#include <string>

#include <Eigen/Core>

#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct FpfhRegistrationParameters {
  /// Both clouds are downsampled to this voxel before the features (FPFH cost grows with density).
  float voxel_size = 0.005f;
  /// FPFH support radius; ~ 5-6 voxels covers enough surface to tell shapes apart.
  float feature_radius = 0.025f;
  /// SampleConsensusPrerejective settings: samples, points per sample, candidate features per point,
  /// edge-length similarity for the prerejection, inlier distance and the inlier fraction of the
  /// source a pose needs to be accepted (its own plausibility test).
  int max_iterations = 4000;
  int samples = 3;
  int correspondence_randomness = 5;
  float similarity_threshold = 0.9f;
  float max_correspondence_distance = 0.0075f;
  /// PCL keeps, among the poses reaching inlier_fraction, the one with the lowest inlier error, so a
  /// low fraction lets a symmetric pose that overlaps one face perfectly (a box turned 180 degrees)
  /// beat the right pose; views of a turntable scan overlap by far more than half.
  float inlier_fraction = 0.5f;
  unsigned int seed = 1;
};

struct FpfhRegistrationResult {
  bool success = false;
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< source -> target
  int inliers = 0;                                          ///< Source points within the inlier distance.
  double inlier_fraction = 0.0;                             ///< inliers / downsampled source points.
  double fitness_score = 0.0;                               ///< PCL's mean squared inlier distance, m^2.
  std::string status;
};

class FpfhRegistration {
 public:
  FpfhRegistration() = default;
  explicit FpfhRegistration(const FpfhRegistrationParameters& parameters) : parameters_(parameters) {}
  const FpfhRegistrationParameters& parameters() const { return parameters_; }

  /// Clouds need normals (PartialCloudBuilder, estimateNormals); they are averaged per voxel with the
  /// positions, which keeps each normal facing the camera that saw it (re-estimating them on a
  /// combined model would need one viewpoint per point).
  void compute(const ViewCloud& source, const ViewCloud& target, FpfhRegistrationResult& result) const;

 private:
  FpfhRegistrationParameters parameters_;
};

}  // namespace kinect3d
