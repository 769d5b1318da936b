#include "kinect3d_modeling/model_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <pcl/common/transforms.h>
#include <pcl/conversions.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>
#include <pcl/surface/mls.h>
#include <pcl/surface/poisson.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_modeling/tsdf_volume.h"
#include "kinect3d_modeling/weighted_mls.h"

namespace kinect3d {
namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// One view's weighted points in the view frame (and its samples when it came with a frame).
struct SampledView {
  ViewCloud cloud;
  std::vector<float> weights;
  ViewSamples samples;
  bool from_frame = false;
};

// Weighted average per voxel of position, normal and colour (weights 1 / sigma^2: the minimum-variance
// estimate of the surface point the voxel holds).
void weightedVoxelAverage(const std::vector<SampledView>& views, const std::vector<ModelViewInput>& inputs, float voxel,
                          ViewCloud& out) {
  struct Sum {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    double w = 0;
  };
  std::unordered_map<uint64_t, Sum> sums;
  const double inv = 1.0 / voxel;
  for (size_t k = 0; k < views.size(); ++k) {
    const Eigen::Matrix4d& T = inputs[k].pose;
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = T.topRightCorner<3, 1>();
    for (size_t i = 0; i < views[k].cloud.size(); ++i) {
      const ViewPoint& q = views[k].cloud[i];
      const double w = views[k].weights[i];
      if (!(w > 0)) continue;
      const Eigen::Vector3d p = R * q.getVector3fMap().cast<double>() + t;
      const Eigen::Vector3d n = R * q.getNormalVector3fMap().cast<double>();
      const int64_t x = static_cast<int64_t>(std::floor(p.x() * inv)) + (1 << 20);
      const int64_t y = static_cast<int64_t>(std::floor(p.y() * inv)) + (1 << 20);
      const int64_t z = static_cast<int64_t>(std::floor(p.z() * inv)) + (1 << 20);
      Sum& s = sums[(static_cast<uint64_t>(x) << 42) | (static_cast<uint64_t>(y) << 21) | static_cast<uint64_t>(z)];
      s.p += w * p;
      s.n += w * n;
      s.c += w * Eigen::Vector3d(q.r, q.g, q.b);
      s.w += w;
    }
  }
  out.clear();
  out.reserve(sums.size());
  for (const auto& [key, s] : sums) {
    ViewPoint p;
    p.getVector3fMap() = (s.p / s.w).cast<float>();
    Eigen::Vector3d n = s.n;
    if (n.norm() > 0) n.normalize();
    p.getNormalVector3fMap() = n.cast<float>();
    const Eigen::Vector3d c = s.c / s.w;
    p.r = static_cast<uint8_t>(std::lround(c.x())), p.g = static_cast<uint8_t>(std::lround(c.y())),
    p.b = static_cast<uint8_t>(std::lround(c.z())), p.a = 255;
    p.curvature = static_cast<float>(s.w);
    out.push_back(p);
  }
  // A deterministic order (the hash map's is not), so the same views give the same model.
  std::sort(out.points.begin(), out.points.end(),
            [](const ViewPoint& a, const ViewPoint& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
  out.width = static_cast<uint32_t>(out.size());
  out.height = 1;
  out.is_dense = true;
}

// Vertices marked uncoloured (curvature < 0) take the colour of the nearest coloured point of `source`.
void colourFromNearest(ViewCloud& vertices, const ViewCloud::ConstPtr& source, bool all) {
  if (!source || source->empty()) return;
  pcl::search::KdTree<ViewPoint> tree;
  tree.setInputCloud(source);
  std::vector<int> k(1);
  std::vector<float> d(1);
  for (ViewPoint& v : vertices) {
    if (!all && v.curvature >= 0) continue;
    if (tree.nearestKSearch(v, 1, k, d) < 1) continue;
    const ViewPoint& s = (*source)[k[0]];
    v.r = s.r, v.g = s.g, v.b = s.b, v.a = 255;
    v.curvature = 0;
  }
}

// The pixel footprint z / f of the sensor at the median depth of the views' points.
float medianFootprint(const std::vector<SampledView>& views, double cloud_focal) {
  std::vector<float> footprints;
  for (const SampledView& v : views) {
    const double f = v.from_frame ? v.samples.focal_native : cloud_focal;
    const size_t step = std::max<size_t>(1, v.cloud.size() / 200);
    for (size_t i = 0; i < v.cloud.size(); i += step) footprints.push_back(static_cast<float>(v.cloud[i].z / f));
  }
  if (footprints.empty()) return 0.f;
  std::nth_element(footprints.begin(), footprints.begin() + footprints.size() / 2, footprints.end());
  return footprints[footprints.size() / 2];
}

void finishMesh(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles, size_t max_hole_edges,
                const ViewCloud::ConstPtr& colour_source, bool recolour_all, pcl::PolygonMesh& mesh,
                std::vector<ClosedHole>* holes, double min_normal_agreement, size_t check_edges) {
  cleanMesh(vertices, triangles);
  orientMesh(vertices, triangles);
  if (max_hole_edges > 0) {
    // Closing may repeat a triangle where a hole is a fold; clean and orient the closed mesh again.
    closeHoles(vertices, triangles, max_hole_edges, holes, min_normal_agreement, check_edges);
    cleanMesh(vertices, triangles);
    orientMesh(vertices, triangles);
  }
  colourFromNearest(vertices, colour_source, recolour_all);
  for (ViewPoint& v : vertices) {
    if (v.r == 0 && v.g == 0 && v.b == 0) v.r = v.g = v.b = 1;  // black is a colour, not "no colour"
    v.curvature = 0;
  }
  mesh = pcl::PolygonMesh();
  pcl::toPCLPointCloud2(vertices, mesh.cloud);
  mesh.polygons = std::move(triangles);
}

}  // namespace

FusionMethod parseFusionMethod(const std::string& name) {
  if (name == "points") return FusionMethod::kPoints;
  if (name == "tsdf") return FusionMethod::kTsdf;
  throw InputError("fusion '" + name + "' is not one of points, tsdf");
}

MesherMethod parseMesherMethod(const std::string& name) {
  if (name == "gp3") return MesherMethod::kGp3;
  if (name == "poisson") return MesherMethod::kPoisson;
  if (name == "tsdf") return MesherMethod::kTsdf;
  throw InputError("mesher '" + name + "' is not one of gp3, poisson, tsdf");
}

std::string toString(FusionMethod method) { return method == FusionMethod::kPoints ? "points" : "tsdf"; }
std::string toString(MesherMethod method) {
  return method == MesherMethod::kGp3 ? "gp3" : method == MesherMethod::kPoisson ? "poisson" : "tsdf";
}

void ModelBuilder::compute(const std::vector<ModelViewInput>& inputs, BuiltModel& model,
                           const std::function<void(ViewCloud::ConstPtr)>& points_ready) const {
  const ModelBuilderParameters& P = parameters_;
  model = BuiltModel();
  if (P.mesher == MesherMethod::kTsdf && P.fusion != FusionMethod::kTsdf)
    throw InputError("model building: the tsdf mesher meshes the TSDF; it needs fusion tsdf");

  // 1. Each view through the sensor model.
  auto start = std::chrono::steady_clock::now();
  std::vector<SampledView> views(inputs.size());
  const ViewSampler sampler(P.sampling);
  bool all_frames = true;
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, P.threads))
  for (int k = 0; k < static_cast<int>(inputs.size()); ++k) {
    const ModelViewInput& in = inputs[k];
    SampledView& v = views[k];
    if (in.frame && in.frame->depth.total() > 0) {
      sampler.compute(*in.frame, v.samples);
      ViewSampler::toCloud(*in.frame, v.samples, v.cloud, v.weights);
      v.from_frame = true;
    } else if (in.cloud) {
      // A cloud without its frame (the modeling node): weights from depth and the normal's incidence.
      v.cloud = *in.cloud;
      for (const ViewPoint& q : v.cloud) {
        const Eigen::Vector3f p = q.getVector3fMap();
        const double c = p.norm() > 0 ? std::abs(q.getNormalVector3fMap().dot(p.normalized())) : 1.0;
        const double s = P.sampling.noise.pointSigma(q.z, P.cloud_focal_px, std::max(c, 1e-3));
        v.weights.push_back(std::isfinite(s) && s > 0 ? static_cast<float>(1.0 / (s * s)) : 0.f);
      }
    }
  }
  size_t points = 0;
  for (const SampledView& v : views) {
    points += v.cloud.size();
    model.removed_edge_pixels += v.samples.removed_edges;
    all_frames = all_frames && v.from_frame;
  }
  if (points == 0) throw InputError("model building: no registered view has points");
  if (P.fusion == FusionMethod::kTsdf && !all_frames)
    throw InputError("model building: TSDF fusion needs each view's depth image (ModelViewInput::frame)");
  model.footprint = medianFootprint(views, P.cloud_focal_px);
  model.voxel = P.fusion_voxel > 0 ? P.fusion_voxel : P.voxel_footprints * model.footprint;
  model.mls_radius = P.mls_radius > 0 ? P.mls_radius : P.mls_radius < 0 ? 0.f : P.mls_footprints * model.footprint;
  const float max_edge = P.mesh_max_edge > 0 ? P.mesh_max_edge : 6.f * model.voxel;
  model.milliseconds["sampling"] = millisecondsSince(start);

  // 2. Fusion.
  start = std::chrono::steady_clock::now();
  model.fused = pcl::make_shared<ViewCloud>();
  model.smoothed = pcl::make_shared<ViewCloud>();
  ViewCloud tsdf_vertices;
  std::vector<pcl::Vertices> tsdf_triangles;
  if (P.fusion == FusionMethod::kTsdf) {
    // The volume spans the views' points between their 0.2 and 99.8 percentiles per axis, grown by 5 %: a
    // few stray readings (background pixels inside a mask) must not blow the grid up.
    std::vector<float> axis[3];
    for (size_t k = 0; k < views.size(); ++k) {
      const Eigen::Matrix4f T = inputs[k].pose.cast<float>();
      const size_t step = std::max<size_t>(1, views[k].cloud.size() / 2000);
      for (size_t i = 0; i < views[k].cloud.size(); i += step) {
        const Eigen::Vector3f p =
            T.topLeftCorner<3, 3>() * views[k].cloud[i].getVector3fMap() + T.topRightCorner<3, 1>();
        for (int a = 0; a < 3; ++a) axis[a].push_back(p[a]);
      }
    }
    Eigen::Vector3f lo, hi;
    for (int a = 0; a < 3; ++a) {
      std::sort(axis[a].begin(), axis[a].end());
      const size_t n = axis[a].size();
      lo[a] = axis[a][n / 500], hi[a] = axis[a][n - 1 - n / 500];
    }
    const Eigen::Vector3f grow = 0.05f * (hi - lo);
    lo -= grow, hi += grow;
    TsdfParameters tp;
    tp.voxel_size = model.voxel;
    tp.truncation = P.tsdf_truncation_voxels * model.voxel;
    TsdfVolume volume(tp, lo, hi);
    for (size_t k = 0; k < views.size(); ++k) {
      volume.integrate(*inputs[k].frame, views[k].samples, inputs[k].pose);
      views[k].samples = ViewSamples();  // integrated: free the images
    }
    pcl::PolygonMesh surface;
    volume.extractMesh(surface);
    pcl::fromPCLPointCloud2(surface.cloud, tsdf_vertices);
    tsdf_triangles = surface.polygons;
    // The model's points: the seen part of the surface (the closed underside is no measurement) of the
    // components that are not stray readings.
    ViewCloud kept = tsdf_vertices;
    std::vector<pcl::Vertices> kept_triangles = tsdf_triangles;
    removeSmallComponents(kept, kept_triangles, 0.05);
    for (const ViewPoint& v : kept)
      if (v.curvature >= 0) model.fused->push_back(v);
    model.fused->width = static_cast<uint32_t>(model.fused->size());
    model.fused->height = 1;
    *model.smoothed = *model.fused;
    model.milliseconds["fusion"] = millisecondsSince(start);
  } else {
    weightedVoxelAverage(views, inputs, model.voxel, *model.fused);
    views.clear();
    if (P.min_confidence > 0 && !model.fused->empty()) {
      std::vector<float> w;
      for (const ViewPoint& p : *model.fused) w.push_back(p.curvature);
      std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
      const float limit = P.min_confidence * w[w.size() / 2];
      ViewCloud confident;
      for (const ViewPoint& p : *model.fused)
        if (p.curvature >= limit) confident.push_back(p);
      confident.width = static_cast<uint32_t>(confident.size());
      confident.height = 1;
      model.fused->swap(confident);
    }
    model.milliseconds["fusion"] = millisecondsSince(start);

    start = std::chrono::steady_clock::now();
    auto cleaned = pcl::make_shared<ViewCloud>();
    if (P.outlier_neighbours > 0 && model.fused->size() > static_cast<size_t>(P.outlier_neighbours)) {
      pcl::StatisticalOutlierRemoval<ViewPoint> sor;
      sor.setInputCloud(model.fused);
      sor.setMeanK(P.outlier_neighbours);
      sor.setStddevMulThresh(P.outlier_stddev);
      sor.filter(*cleaned);
    } else {
      *cleaned = *model.fused;
    }
    if (model.mls_radius > 0 && cleaned->size() > 10) {
      auto sample = pcl::make_shared<pcl::Indices>();
      if (P.mls_sample_voxels > 0) {
        // Stratified: the cells hold the fused points; every cell keeps its share n * r of fits (r = cells /
        // points: one fit per cell on average), the fractional part by a pseudo-random draw fixed by the cell.
        // A cell of a thick shell keeps one or two of its points, an isolated stray point stays with
        // probability r like any other point, so the model's share of outliers (and eq. 3.7's RMSE) stays
        // what it was with every point fitted. The cell's most confident points (summed weight) are kept.
        const double inv = 1.0 / (P.mls_sample_voxels * model.voxel);
        std::unordered_map<uint64_t, std::vector<int>> cells;
        cells.reserve(cleaned->size());
        for (int i = 0; i < static_cast<int>(cleaned->size()); ++i) {
          const ViewPoint& q = (*cleaned)[i];
          const uint64_t x = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.x * inv)) + (1 << 20));
          const uint64_t y = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.y * inv)) + (1 << 20));
          const uint64_t z = static_cast<uint64_t>(static_cast<int64_t>(std::floor(q.z * inv)) + (1 << 20));
          cells[(x << 42) | (y << 21) | z].push_back(i);
        }
        const double r = static_cast<double>(cells.size()) / cleaned->size();
        sample->reserve(cells.size() + 1);
        for (auto& [key, members] : cells) {
          uint64_t h = key * 0x9E3779B97F4A7C15ull;  // splitmix64 of the cell: the same draw on every run
          h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
          h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
          h ^= h >> 31;
          const double share = r * members.size(), u = static_cast<double>(h >> 11) * 0x1.0p-53;
          const size_t keep =
              std::min(members.size(), static_cast<size_t>(std::floor(share)) + (u < share - std::floor(share)));
          std::partial_sort(members.begin(), members.begin() + keep, members.end(), [&](int a, int b) {
            const float wa = (*cleaned)[a].curvature, wb = (*cleaned)[b].curvature;
            return wa > wb || (wa == wb && a < b);
          });
          sample->insert(sample->end(), members.begin(), members.begin() + keep);
        }
        std::sort(sample->begin(), sample->end());  // the fused order, not the hash map's
      }
      if (P.mls_weighted) {
        // Eq. 3.5 with each fused point weighted by its confidence (weighted_mls.h): the fit of the readings
        // behind the voxels, whose noise falls as views are added.
        std::vector<float> weights(cleaned->size());
        for (size_t i = 0; i < cleaned->size(); ++i) weights[i] = std::max(0.f, (*cleaned)[i].curvature);
        WeightedMlsParameters wp;
        wp.radius = model.mls_radius;
        wp.polynomial_order = P.mls_polynomial_order;
        wp.min_normal_agreement = P.mls_normal_agreement;
        wp.threads = std::max(1, P.threads);
        WeightedMovingLeastSquares(wp).compute(cleaned, weights, *sample, *model.smoothed);
      } else {
        // Eq. 3.5: local tangent plane H, polynomial g of the heights, Gaussian weight theta of radius^2
        // (PCL's default sqr_gauss_param = radius^2). Normals come out of the fit.
        pcl::MovingLeastSquares<ViewPoint, ViewPoint> mls;
        mls.setInputCloud(cleaned);
        // Unsorted radius search: the fit sums over the neighbours in any order, and sorting ~100 of them per
        // point costs as much as a tenth of MLS.
        mls.setSearchMethod(pcl::make_shared<pcl::search::KdTree<ViewPoint>>(false));
        mls.setSearchRadius(model.mls_radius);
        mls.setPolynomialOrder(P.mls_polynomial_order);
        mls.setComputeNormals(true);
        mls.setNumberOfThreads(std::max(1, P.threads));
        if (!sample->empty()) mls.setIndices(sample);
        mls.process(*model.smoothed);
        const pcl::PointIndicesPtr from = mls.getCorrespondingIndices();
        // PCL's threads append their fits in the order they finish (schedule(dynamic) and one list per thread,
        // concatenated), so with two threads the points come out in an order that changes from run to run, and
        // GP3, which grows its mesh in point order, gave a different mesh each time (bunny 45 views: 772-778
        // boundary edges). Each fitted point is one fused point's projection: put them back in the fused order,
        // the one-thread order, whatever the threads did.
        {
          std::vector<size_t> order(model.smoothed->size());
          std::iota(order.begin(), order.end(), 0);
          std::sort(order.begin(), order.end(),
                    [&](size_t a, size_t b) { return from->indices[a] < from->indices[b]; });
          ViewCloud sorted;
          sorted.resize(order.size());
          pcl::Indices sorted_from(order.size());
          for (size_t i = 0; i < order.size(); ++i) {
            sorted[i] = (*model.smoothed)[order[i]];
            sorted_from[i] = from->indices[order[i]];
          }
          sorted.header = model.smoothed->header;
          model.smoothed->swap(sorted);
          from->indices.swap(sorted_from);
        }
        // MLS normals have an arbitrary sign: orient them like the fused normal of the point each was projected
        // from (towards the cameras); MLS says which one that is, no search needed.
        for (size_t i = 0; i < model.smoothed->size(); ++i) {
          ViewPoint& p = (*model.smoothed)[i];
          const ViewPoint& q = (*cleaned)[from->indices[i]];
          if (p.normal_x * q.normal_x + p.normal_y * q.normal_y + p.normal_z * q.normal_z < 0) {
            p.normal_x = -p.normal_x, p.normal_y = -p.normal_y, p.normal_z = -p.normal_z;
          }
        }
      }
    } else {
      *model.smoothed = *cleaned;
    }
    for (ViewPoint& p : model.smoothed->points) p.curvature = 0;
    model.milliseconds["mls"] = millisecondsSince(start);
  }

  if (points_ready) points_ready(model.smoothed);

  // 3. Meshing.
  start = std::chrono::steady_clock::now();
  ViewCloud vertices;
  std::vector<pcl::Vertices> triangles;
  if (P.mesher == MesherMethod::kTsdf) {
    vertices = tsdf_vertices;
    triangles = std::move(tsdf_triangles);
    removeSmallComponents(vertices, triangles, 0.05);
    finishMesh(vertices, triangles, 0, model.fused, false, model.mesh, &model.holes, 0.0, 0);
  } else if (model.smoothed->size() >= 3 && P.mesher == MesherMethod::kGp3) {
    pcl::GreedyProjectionTriangulation<ViewPoint> gp3;
    gp3.setSearchRadius(max_edge);
    gp3.setMu(P.mesh_mu);
    gp3.setMaximumNearestNeighbors(P.mesh_max_neighbours);
    gp3.setMaximumSurfaceAngle(M_PI / 4);
    gp3.setMinimumAngle(M_PI / 18);
    gp3.setMaximumAngle(2 * M_PI / 3);
    gp3.setNormalConsistency(true);
    // GP3's reconstruct() gives the tree its cloud (building it once); setting it here would build it twice.
    gp3.setInputCloud(model.smoothed);
    gp3.setSearchMethod(pcl::make_shared<pcl::search::KdTree<ViewPoint>>());
    std::vector<pcl::Vertices> polygons;
    gp3.reconstruct(polygons);
    model.milliseconds["gp3"] = millisecondsSince(start);
    vertices = *model.smoothed;
    finishMesh(vertices, polygons, P.max_hole_edges, nullptr, false, model.mesh, &model.holes, P.hole_normal_agreement,
               P.hole_check_edges);
  } else if (model.smoothed->size() >= 3) {
    pcl::Poisson<ViewPoint> poisson;
    poisson.setDepth(P.poisson_depth);
    poisson.setManifold(true);
    poisson.setScale(1.5f);  // room around the data, so the closed surface is not cut by the octree's box
    poisson.setOutputPolygons(false);
    poisson.setThreads(std::max(1, P.threads));
    poisson.setInputCloud(model.smoothed);
    pcl::PolygonMesh surface;
    poisson.reconstruct(surface);
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::fromPCLPointCloud2(surface.cloud, xyz);
    vertices.resize(xyz.size());
    for (size_t i = 0; i < xyz.size(); ++i) {
      vertices[i].getVector3fMap() = xyz[i].getVector3fMap();
      vertices[i].curvature = -1;
    }
    // Normals and colours from the nearest model point (the implicit function's gradient faces out like them).
    pcl::search::KdTree<ViewPoint> tree;
    tree.setInputCloud(model.smoothed);
    std::vector<int> k(1);
    std::vector<float> d(1);
    for (ViewPoint& v : vertices) {
      if (tree.nearestKSearch(v, 1, k, d) < 1) continue;
      const ViewPoint& s = (*model.smoothed)[k[0]];
      v.getNormalVector3fMap() = s.getNormalVector3fMap();
      v.r = s.r, v.g = s.g, v.b = s.b, v.a = 255;
      v.curvature = d[0];  // squared distance to the data
    }
    // Trim to the data's support: drop whole components (closed surfaces the solver adds away from the
    // data) none of whose vertices lies within 2 voxels of a model point; cutting faces would open the mesh.
    triangles = surface.polygons;
    cleanMesh(vertices, triangles);
    {
      std::vector<int> parent(vertices.size());
      std::iota(parent.begin(), parent.end(), 0);
      std::function<int(int)> find = [&](int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
      for (const auto& t : triangles) {
        parent[find(t.vertices[1])] = find(t.vertices[0]);
        parent[find(t.vertices[2])] = find(t.vertices[0]);
      }
      const float near = 4.f * model.voxel * model.voxel;
      std::vector<uint8_t> supported(vertices.size(), 0);
      for (size_t i = 0; i < vertices.size(); ++i)
        if (vertices[i].curvature <= near) supported[find(static_cast<int>(i))] = 1;
      std::vector<pcl::Vertices> kept;
      for (const auto& t : triangles)
        if (supported[find(t.vertices[0])]) kept.push_back(t);
      triangles.swap(kept);
    }
    for (ViewPoint& v : vertices) v.curvature = 0;
    removeSmallComponents(vertices, triangles, 0.05);
    // Removing the solver's zero-area triangles leaves slits of a few edges: close those.
    finishMesh(vertices, triangles, 30, nullptr, false, model.mesh, &model.holes, 0.0, 0);
  }
  model.milliseconds["meshing"] = millisecondsSince(start);

  // 4. Vertex colours blended from the views' images (view_color_blender.h), with the final poses.
  start = std::chrono::steady_clock::now();
  std::vector<ColorView> color_views;
  for (const ModelViewInput& v : inputs) {
    if (v.frame) color_views.push_back({v.frame, v.pose});
  }
  model.color = ColorBlendStats();
  if (!color_views.empty() && P.color.mode != ColorBlendMode::kFused && !model.mesh.polygons.empty()) {
    ViewCloud mesh_vertices;
    pcl::fromPCLPointCloud2(model.mesh.cloud, mesh_vertices);
    ViewColorBlender(P.color).compute(color_views, mesh_vertices, &model.color);
    pcl::toPCLPointCloud2(mesh_vertices, model.mesh.cloud);
    model.milliseconds["color"] = millisecondsSince(start);
  }
  start = std::chrono::steady_clock::now();
  model.quality = checkMesh(model.mesh);
  model.milliseconds["mesh_check"] = millisecondsSince(start);
}

}  // namespace kinect3d
