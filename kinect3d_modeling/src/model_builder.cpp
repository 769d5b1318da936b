#include "kinect3d_modeling/model_builder.h"

#include <pcl/common/transforms.h>
#include <pcl/conversions.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>
#include <pcl/surface/mls.h>

#include "kinect3d_capture/error.h"

namespace kinect3d {

void ModelBuilder::compute(const std::vector<ModelViewInput>& views, BuiltModel& model) const {
  auto merged = pcl::make_shared<ViewCloud>();
  for (const ModelViewInput& v : views) {
    if (!v.cloud || v.cloud->empty()) continue;
    ViewCloud moved;
    pcl::transformPointCloudWithNormals(*v.cloud, moved, v.pose.cast<float>());
    *merged += moved;
  }
  if (merged->empty()) throw InputError("model building: no registered view has points");

  model.fused = pcl::make_shared<ViewCloud>();
  if (parameters_.fusion_voxel > 0) {
    voxelDownsample(*merged, parameters_.fusion_voxel, *model.fused);
  } else {
    *model.fused = *merged;
  }

  auto cleaned = pcl::make_shared<ViewCloud>();
  if (parameters_.outlier_neighbours > 0 && model.fused->size() > static_cast<size_t>(parameters_.outlier_neighbours)) {
    pcl::StatisticalOutlierRemoval<ViewPoint> sor;
    sor.setInputCloud(model.fused);
    sor.setMeanK(parameters_.outlier_neighbours);
    sor.setStddevMulThresh(parameters_.outlier_stddev);
    sor.filter(*cleaned);
  } else {
    *cleaned = *model.fused;
  }

  model.smoothed = pcl::make_shared<ViewCloud>();
  auto tree = pcl::make_shared<pcl::search::KdTree<ViewPoint>>();
  if (parameters_.mls_radius > 0 && cleaned->size() > 10) {
    // Eq. 3.5: local tangent plane H, polynomial g of the heights, Gaussian weight theta of radius^2
    // (PCL's default sqr_gauss_param = radius^2). Normals come out of the fit.
    pcl::MovingLeastSquares<ViewPoint, ViewPoint> mls;
    mls.setInputCloud(cleaned);
    mls.setSearchMethod(tree);
    mls.setSearchRadius(parameters_.mls_radius);
    mls.setPolynomialOrder(parameters_.mls_polynomial_order);
    mls.setComputeNormals(true);
    mls.process(*model.smoothed);
    // MLS normals have an arbitrary sign: orient them like the fused normals (towards the cameras).
    pcl::search::KdTree<ViewPoint> fused_tree;
    fused_tree.setInputCloud(cleaned);
    std::vector<int> k(1);
    std::vector<float> d(1);
    for (ViewPoint& p : model.smoothed->points) {
      if (fused_tree.nearestKSearch(p, 1, k, d) < 1) continue;
      const ViewPoint& q = (*cleaned)[k[0]];
      if (p.normal_x * q.normal_x + p.normal_y * q.normal_y + p.normal_z * q.normal_z < 0) {
        p.normal_x = -p.normal_x, p.normal_y = -p.normal_y, p.normal_z = -p.normal_z;
      }
    }
  } else {
    *model.smoothed = *cleaned;
  }

  model.mesh = pcl::PolygonMesh();
  if (model.smoothed->size() >= 3) {
    pcl::GreedyProjectionTriangulation<ViewPoint> gp3;
    gp3.setSearchRadius(parameters_.mesh_max_edge);
    gp3.setMu(parameters_.mesh_mu);
    gp3.setMaximumNearestNeighbors(parameters_.mesh_max_neighbours);
    gp3.setMaximumSurfaceAngle(M_PI / 4);
    gp3.setMinimumAngle(M_PI / 18);
    gp3.setMaximumAngle(2 * M_PI / 3);
    gp3.setNormalConsistency(true);
    auto mesh_tree = pcl::make_shared<pcl::search::KdTree<ViewPoint>>();
    mesh_tree->setInputCloud(model.smoothed);
    gp3.setInputCloud(model.smoothed);
    gp3.setSearchMethod(mesh_tree);
    gp3.reconstruct(model.mesh);
    // Vertex colours: the mesh's vertex cloud is the smoothed cloud (x y z rgb normals).
    pcl::toPCLPointCloud2(*model.smoothed, model.mesh.cloud);
  }
}

}  // namespace kinect3d
