#include "kinect3d_registration/fpfh_registration.h"

#include <cstdlib>

#include <pcl/features/fpfh.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

namespace kinect3d {

namespace {

using Features = pcl::PointCloud<pcl::FPFHSignature33>;

void prepare(const ViewCloud& input, const FpfhRegistrationParameters& p, ViewCloud::Ptr& cloud,
             Features::Ptr& features) {
  cloud = pcl::make_shared<ViewCloud>();
  voxelDownsample(input, p.voxel_size, *cloud);
  features = pcl::make_shared<Features>();
  pcl::FPFHEstimation<ViewPoint, ViewPoint, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(cloud);
  fpfh.setInputNormals(cloud);
  fpfh.setSearchMethod(pcl::make_shared<pcl::search::KdTree<ViewPoint>>());
  fpfh.setRadiusSearch(p.feature_radius);
  fpfh.compute(*features);
}

}  // namespace

void FpfhRegistration::compute(const ViewCloud& source, const ViewCloud& target, FpfhRegistrationResult& result) const {
  result = FpfhRegistrationResult{};
  ViewCloud::Ptr src, tgt;
  Features::Ptr src_features, tgt_features;
  prepare(source, parameters_, src, src_features);
  prepare(target, parameters_, tgt, tgt_features);
  if (src->size() < 10 || tgt->size() < 10) {
    result.status = "FPFH: too few points (" + std::to_string(src->size()) + " source, " + std::to_string(tgt->size()) +
                    " target after downsampling)";
    return;
  }
  // SampleConsensusPrerejective draws from std::rand(); seed it for repeatable runs.
  std::srand(parameters_.seed);
  pcl::SampleConsensusPrerejective<ViewPoint, ViewPoint, pcl::FPFHSignature33> sac;
  sac.setInputSource(src);
  sac.setSourceFeatures(src_features);
  sac.setInputTarget(tgt);
  sac.setTargetFeatures(tgt_features);
  sac.setMaximumIterations(parameters_.max_iterations);
  sac.setNumberOfSamples(parameters_.samples);
  sac.setCorrespondenceRandomness(parameters_.correspondence_randomness);
  sac.setSimilarityThreshold(parameters_.similarity_threshold);
  sac.setMaxCorrespondenceDistance(parameters_.max_correspondence_distance);
  sac.setInlierFraction(parameters_.inlier_fraction);
  ViewCloud aligned;
  sac.align(aligned);
  result.transform = sac.getFinalTransformation().cast<double>();
  result.inliers = static_cast<int>(sac.getInliers().size());
  result.inlier_fraction = static_cast<double>(result.inliers) / src->size();
  result.fitness_score = sac.getFitnessScore(parameters_.max_correspondence_distance);
  result.success = sac.hasConverged();
  result.status = result.success
                      ? "ok"
                      : "FPFH sample consensus found no pose with " +
                            std::to_string(static_cast<int>(parameters_.inlier_fraction * 100)) + "% inliers (best " +
                            std::to_string(result.inliers) + " of " + std::to_string(src->size()) + ")";
}

}  // namespace kinect3d
