#include "cli/pcl_alignment_baselines.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <pcl/common/eigen.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/elch.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/lum.h>
#include <pcl/search/kdtree.h>
#include <Eigen/Geometry>
// LUM's template bodies are only in the header with PCL_NO_PRECOMPILE; include them for our point type.
#include <pcl/registration/impl/lum.hpp>

namespace kinect3d::cli {
namespace {

/// The registered views (with points) and their clouds, thinned by PCL's UniformSampling (it keeps one
/// original point per voxel, so positions and unit normals stay as measured).
struct GraphInput {
  std::vector<int> index;                 ///< Input view of each vertex.
  std::vector<ViewCloud::Ptr> local;      ///< Own optical frame.
  std::vector<ViewCloud::Ptr> in_object;  ///< At the pairwise pose.
};

GraphInput graphInput(const std::vector<AlignmentView>& views, float voxel) {
  GraphInput g;
  for (size_t i = 0; i < views.size(); ++i) {
    const AlignmentView& v = views[i];
    if (!v.registered || !v.cloud || v.cloud->empty()) continue;
    ViewCloud::Ptr local(new ViewCloud);
    if (voxel > 0) {
      pcl::UniformSampling<ViewPoint> sampling;
      sampling.setInputCloud(v.cloud);
      sampling.setRadiusSearch(voxel);
      sampling.filter(*local);
    } else {
      *local = *v.cloud;
    }
    ViewCloud::Ptr moved(new ViewCloud);
    pcl::transformPointCloudWithNormals(*local, *moved, Eigen::Matrix4f(v.pose.cast<float>()));
    g.index.push_back(static_cast<int>(i));
    g.local.push_back(local);
    g.in_object.push_back(moved);
  }
  return g;
}

std::vector<ViewCloud::ConstPtr> constClouds(const std::vector<ViewCloud::Ptr>& clouds) {
  return std::vector<ViewCloud::ConstPtr>(clouds.begin(), clouds.end());
}

/// The frame LUM works in, as a transform from the object frame: the object's centre (the centroid of
/// the registered clouds) at the origin and the poses' common rotation axis on +z. The axis is the mean
/// of the poses' angle-axis directions, signs made consistent (a turn past 180 deg flips the axis Eigen
/// reports), over the poses turned more than 5 deg; z stays when no pose turned.
Eigen::Matrix4d objectCentredTurntableFrame(const std::vector<AlignmentView>& views, const GraphInput& g) {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero(), centre = Eigen::Vector3d::Zero();
  size_t points = 0;
  for (size_t k = 0; k < g.index.size(); ++k) {
    const Eigen::AngleAxisd r(Eigen::Matrix3d(views[g.index[k]].pose.topLeftCorner<3, 3>()));
    if (r.angle() > 5.0 * M_PI / 180.0) axis += (axis.dot(r.axis()) < 0 ? -1.0 : 1.0) * r.axis();
    for (const auto& p : *g.in_object[k]) centre += p.getVector3fMap().cast<double>();
    points += g.in_object[k]->size();
  }
  if (points > 0) centre /= static_cast<double>(points);
  Eigen::Matrix4d frame = Eigen::Matrix4d::Identity();
  if (axis.norm() > 0)
    frame.topLeftCorner<3, 3>() =
        Eigen::Quaterniond::FromTwoVectors(axis.normalized(), Eigen::Vector3d::UnitZ()).matrix();
  frame.topRightCorner<3, 1>() = -frame.topLeftCorner<3, 3>() * centre;
  return frame;
}

void startResult(const std::vector<AlignmentView>& views, PclAlignmentResult& result) {
  result = PclAlignmentResult();
  for (const AlignmentView& v : views) result.poses.push_back(v.pose);
}

}  // namespace

void pclElch(const std::vector<AlignmentView>& views, const PclAlignmentParameters& parameters,
             PclAlignmentResult& result) {
  startResult(views, result);
  const GraphInput g = graphInput(views, parameters.voxel_size);
  if (g.index.size() < 3) {
    result.status = "fewer than 3 registered views; poses left as registered";
    return;
  }
  LoopClosureCandidate loop;
  LoopClosureDetector(parameters.loop).detect(constClouds(g.in_object), loop);
  if (!loop.found) {
    result.status = "no loop closure; poses left as registered";
    return;
  }
  result.start = g.index[loop.start];
  result.end = g.index[loop.end];
  result.edges = 1;

  pcl::registration::ELCH<ViewPoint> elch;
  // ELCH transforms the clouds it is given in place: give it copies.
  for (const auto& cloud : g.in_object) elch.addPointCloud(ViewCloud::Ptr(new ViewCloud(*cloud)));
  elch.setLoopStart(loop.start);
  elch.setLoopEnd(loop.end);
  auto icp = pcl::make_shared<pcl::IterativeClosestPointWithNormals<ViewPoint, ViewPoint>>();
  icp->setMaxCorrespondenceDistance(parameters.elch_icp_max_correspondence);
  icp->setMaximumIterations(parameters.elch_icp_iterations);
  icp->setTransformationEpsilon(1e-10);
  icp->setEuclideanFitnessEpsilon(1e-12);
  elch.setReg(icp);
  elch.compute();
  const auto& graph = *elch.getLoopGraph();
  for (size_t k = 0; k < g.index.size(); ++k) {
    const Eigen::Matrix4d correction = graph[k].transform.matrix().cast<double>();
    result.poses[g.index[k]] = correction * views[g.index[k]].pose;
  }
  result.aligned = icp->hasConverged();
  std::ostringstream status;
  status << (result.aligned ? "ok" : "loop ICP did not converge") << ": loop " << views[result.start].view_id << " <-> "
         << views[result.end].view_id << ", ICP fitness " << icp->getFitnessScore();
  result.status = status.str();
}

void pclLum(const std::vector<AlignmentView>& views, const PclAlignmentParameters& parameters,
            PclAlignmentResult& result) {
  startResult(views, result);
  const GraphInput g = graphInput(views, parameters.voxel_size);
  const int n = static_cast<int>(g.index.size());
  if (n < 2) {
    result.status = "fewer than 2 registered views; poses left as registered";
    return;
  }
  // Edges: every pair that overlaps enough, and each view with the previous one so no vertex is left
  // without a constraint.
  LoopClosureCandidate loop;
  Eigen::MatrixXd f;
  LoopClosureDetector(parameters.loop).detect(constClouds(g.in_object), loop, &f);
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (j == i + 1 || f(i, j) > parameters.lum_min_overlap) edges.emplace_back(i, j);
  result.edges = static_cast<int>(edges.size());

  // LUM keeps each pose as x, y, z, roll, pitch, yaw and linearises about the current estimate with
  // an incidence matrix (LUM::incidenceCorrection) written for rotations composed x-y-z, while its
  // poses are turned into transforms z-y-x (pcl::getTransformation): the two agree only for small
  // angles, and a turntable turn is not small. So, as PCL's pcl_lum tool feeds it, LUM gets clouds
  // already in the common frame with zero poses and solves for small corrections; each round folds
  // them into the poses and starts a fresh LUM. The common frame puts the object's centre at the
  // origin (the linearisation is about the origin; view 0's camera is 0.7 m away) and the turn on z.
  const Eigen::Matrix4d up = objectCentredTurntableFrame(views, g), down = up.inverse();
  std::vector<Eigen::Matrix4d> pose(n);  // view -> LUM frame
  for (int k = 0; k < n; ++k) pose[k] = up * views[g.index[k]].pose;
  int constrained = 0, solved = 0;
  for (int round = 0; round < parameters.lum_rounds; ++round) {
    pcl::registration::LUM<ViewPoint> lum;
    lum.setMaxIterations(parameters.lum_iterations);
    lum.setConvergenceThreshold(parameters.lum_convergence);
    std::vector<ViewCloud::Ptr> moved(n);
    std::vector<pcl::search::KdTree<ViewPoint>::Ptr> trees(n);
    for (int k = 0; k < n; ++k) {
      moved[k].reset(new ViewCloud);
      pcl::transformPointCloud(*g.local[k], *moved[k], Eigen::Matrix4f(pose[k].cast<float>()));
      trees[k].reset(new pcl::search::KdTree<ViewPoint>);
      trees[k]->setInputCloud(moved[k]);
      lum.addPointCloud(moved[k]);
    }
    constrained = 0;
    for (const auto& [i, j] : edges) {
      pcl::registration::CorrespondenceEstimation<ViewPoint, ViewPoint> estimation;
      estimation.setInputSource(moved[j]);
      estimation.setInputTarget(moved[i]);
      estimation.setSearchMethodSource(trees[j], true);
      estimation.setSearchMethodTarget(trees[i], true);
      pcl::CorrespondencesPtr correspondences(new pcl::Correspondences);
      estimation.determineReciprocalCorrespondences(*correspondences, parameters.lum_correspondence_distance);
      if (correspondences->size() < 3) continue;  // too few pairs: no edge this round
      lum.setCorrespondences(j, i, correspondences);
      ++constrained;
    }
    if (constrained == 0) break;
    lum.compute();
    ++solved;
    for (int k = 1; k < n; ++k) pose[k] = lum.getTransformation(k).matrix().cast<double>() * pose[k];
  }
  if (solved == 0) {
    result.status = "no view pair has correspondences; poses left as registered";
    return;
  }
  for (int k = 0; k < n; ++k) result.poses[g.index[k]] = down * pose[k];
  result.aligned = true;
  std::ostringstream status;
  status << "ok: " << n << " views, " << edges.size() << " edges (" << constrained
         << " with correspondences in the last round), " << solved << " rounds";
  result.status = status.str();
}

}  // namespace kinect3d::cli
