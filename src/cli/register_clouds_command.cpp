// kinect3d register-clouds SOURCE TARGET [--init T.txt]: geometry-only registration of two point
// clouds (PCD or PLY, colour ignored): FPFH + sample consensus for the coarse pose (unless --init
// gives one), then point-to-plane ICP (kinect3d_registration/sift_icp.h without the SIFT term).
// Prints the 4x4 source -> target transform.
#include <cstdio>
#include <fstream>
#include <iostream>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "cli/command.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_registration/fpfh_registration.h"
#include "kinect3d_registration/partial_cloud.h"
#include "kinect3d_registration/sift_icp.h"

namespace kinect3d::cli {
namespace {

ViewCloud::Ptr loadCloud(const std::string& path, float voxel, float normal_radius) {
  pcl::PCLPointCloud2 blob;
  const auto ends = [&](const std::string& ext) {
    return path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  };
  int rc = -1;
  if (ends(".pcd")) {
    rc = pcl::io::loadPCDFile(path, blob);
  } else if (ends(".ply")) {
    rc = pcl::io::loadPLYFile(path, blob);
  } else {
    throw InputError(path + ": not a .pcd or .ply file");
  }
  if (rc < 0 || blob.width * blob.height == 0) throw InputError(path + ": cannot read a point cloud from it");
  bool has_normals = false;
  for (const auto& field : blob.fields) has_normals |= field.name == "normal_x";
  ViewCloud raw;
  pcl::fromPCLPointCloud2(blob, raw);
  ViewCloud finite;
  for (const auto& p : raw)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) finite.push_back(p);
  if (finite.empty()) throw InputError(path + ": the cloud has no finite points");
  auto cloud = pcl::make_shared<ViewCloud>();
  if (!has_normals) {
    // No normals in the file: estimate them facing the sensor origin the file records.
    voxelDownsample(finite, 0.0f, *cloud);
    estimateNormals(*cloud, normal_radius, 5, raw.sensor_origin_.head<3>());
    ViewCloud down;
    voxelDownsample(*cloud, voxel, down);
    *cloud = down;
  } else {
    voxelDownsample(finite, voxel, *cloud);
  }
  if (cloud->size() < 10) throw InputError(path + ": fewer than 10 points with normals");
  return cloud;
}

Eigen::Matrix4d readMatrix(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": initial transform file not found");
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i)
    if (!(f >> T(i / 4, i % 4))) throw InputError(path + ": expected 16 numbers (a 4x4 matrix, row by row)");
  return T;
}

int runRegisterClouds(int argc, char** argv) {
  std::string source_path, target_path, init;
  float voxel = 0.003f, normal_radius = 0.01f;
  FpfhRegistrationParameters fpfh;
  SiftIcpParameters icp;
  icp.use_feature_term = false;
  icp.metric = IcpMetric::kPointToPlane;
  po::options_description options("register-clouds options");
  options.add_options()("source", po::value(&source_path)->required(), "source cloud (.pcd/.ply)")    //
      ("target", po::value(&target_path)->required(), "target cloud (.pcd/.ply)")                     //
      ("init", po::value(&init), "initial source -> target transform (4x4, row by row); skips FPFH")  //
      ("voxel_size", po::value(&voxel)->default_value(voxel), "voxel of both clouds (m)")             //
      ("normal_radius", po::value(&normal_radius)->default_value(normal_radius),
       "normal radius for clouds without normals (m)")                                                            //
      ("fpfh_voxel_size", po::value(&fpfh.voxel_size)->default_value(fpfh.voxel_size), "FPFH voxel (m)")          //
      ("feature_radius", po::value(&fpfh.feature_radius)->default_value(fpfh.feature_radius), "FPFH radius (m)")  //
      ("max_iterations", po::value(&icp.max_iterations)->default_value(icp.max_iterations), "ICP iterations")     //
      ("fitness_distance", po::value(&icp.fitness_distance)->default_value(icp.fitness_distance),
       "inlier distance of fitness and RMSE (m)");
  po::positional_options_description pos;
  pos.add("source", 1).add("target", 1);
  po::variables_map vm;
  if (!parseOptions(argc, argv, "register-clouds SOURCE TARGET [--init T.txt]", options, pos, &vm)) return 0;

  const ViewCloud::Ptr source = loadCloud(source_path, voxel, normal_radius);
  const ViewCloud::Ptr target = loadCloud(target_path, voxel, normal_radius);
  Eigen::Matrix4d initial = Eigen::Matrix4d::Identity();
  if (!init.empty()) {
    initial = readMatrix(init);
  } else {
    FpfhRegistrationResult coarse;
    FpfhRegistration(fpfh).compute(*source, *target, coarse);
    if (!coarse.success) {
      std::cerr << "kinect3d register-clouds: cannot register " << source_path << " to " << target_path << ": "
                << coarse.status << " (give --init)\n";
      return 3;
    }
    initial = coarse.transform;
    std::fprintf(stderr, "FPFH: %d inliers (%.0f%% of the source)\n", coarse.inliers, 100 * coarse.inlier_fraction);
  }
  SiftIcp fine(icp);
  fine.setInputSource(source);
  fine.setInputTarget(target);
  SiftIcpResult result;
  fine.compute(initial, result);
  std::fprintf(stderr, "ICP: %d iterations%s, fitness %.3f, RMSE %.2f mm, constraint %.3f\n", result.iterations,
               result.converged ? "" : " (not converged)", result.fitness, result.rmse * 1e3, result.constraint_ratio);
  for (int i = 0; i < 4; ++i)
    std::printf("%.9f %.9f %.9f %.9f\n", result.transform(i, 0), result.transform(i, 1), result.transform(i, 2),
                result.transform(i, 3));
  return 0;
}

}  // namespace

KINECT3D_COMMAND("register-clouds", "geometry-only registration of two clouds (FPFH + point-to-plane ICP)",
                 runRegisterClouds);

}  // namespace kinect3d::cli
