#include "kinect3d_modeling/model_builder.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <pcl/conversions.h>

#include <filesystem>

#include <pcl/io/ply_io.h>

#include "kinect3d_capture/error.h"
#include "kinect3d_modeling/mesh_repair.h"
#include "kinect3d_modeling/model_writer.h"

namespace kinect3d {
namespace {

// A noisy view of the plane z = 0.8 m (in the view's frame), 6 x 6 cm, 1 mm grid, with colour.
ViewCloud::Ptr noisyPlaneView(float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, sigma);
  auto c = pcl::make_shared<ViewCloud>();
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      ViewPoint p;
      p.x = -0.03f + 0.001f * i;
      p.y = -0.03f + 0.001f * j;
      p.z = 0.8f + noise(rng);
      p.normal_x = 0, p.normal_y = 0, p.normal_z = -1;
      p.r = 200, p.g = 50, p.b = 10;
      c->push_back(p);
    }
  }
  return c;
}

double rmsFromPlane(const ViewCloud& c, float z) {
  double s = 0;
  for (const auto& p : c) s += (p.z - z) * (p.z - z);
  return std::sqrt(s / c.size());
}

// A noisy (sigma) view of the sphere of radius r at the origin from a camera at `eye` looking at it, with a
// mask and a colour that depends on the side (x > 0 red, else blue); `pose` = view -> object.
std::shared_ptr<const RGBDFrame> sphereView(const Eigen::Vector3d& eye, double r, double sigma, unsigned seed,
                                            Eigen::Matrix4d& pose) {
  const Eigen::Vector3d zc = (-eye).normalized();
  const Eigen::Vector3d xc = zc.cross(Eigen::Vector3d(0, 1, 0.1)).normalized(), yc = zc.cross(xc);
  pose.setIdentity();
  pose.block<3, 1>(0, 0) = xc, pose.block<3, 1>(0, 1) = yc, pose.block<3, 1>(0, 2) = zc, pose.block<3, 1>(0, 3) = eye;
  auto f = std::make_shared<RGBDFrame>();
  f->intrinsics = CameraIntrinsics::kinect1();
  f->intrinsics.width = 160, f->intrinsics.height = 160, f->intrinsics.cx = 79.5, f->intrinsics.cy = 79.5;
  f->depth = cv::Mat(160, 160, CV_32F, cv::Scalar(std::nanf("")));
  f->mask = cv::Mat::zeros(160, 160, CV_8U);
  f->rgb = cv::Mat(160, 160, CV_8UC3, cv::Scalar(0, 255, 0));
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, static_cast<float>(sigma));
  const Eigen::Vector3d centre = pose.topLeftCorner<3, 3>().transpose() * (-eye);
  for (int v = 0; v < 160; ++v) {
    for (int u = 0; u < 160; ++u) {
      const Eigen::Vector3d d = Eigen::Vector3d((u - 79.5) / 525.0, (v - 79.5) / 525.0, 1.0).normalized();
      const double b = d.dot(centre), disc = b * b - (centre.squaredNorm() - r * r);
      if (disc < 0) continue;
      const double t = b - std::sqrt(disc);
      f->depth.at<float>(v, u) = static_cast<float>(t * d.z()) + noise(rng);
      f->mask.at<uint8_t>(v, u) = 255;
      const Eigen::Vector3d x = pose.topLeftCorner<3, 3>() * (t * d) + eye;
      f->rgb.at<cv::Vec3b>(v, u) = x.x() > 0 ? cv::Vec3b(220, 20, 20) : cv::Vec3b(20, 20, 220);
    }
  }
  return f;
}

std::vector<ModelViewInput> sphereViews(double r) {
  std::vector<ModelViewInput> views;
  for (int k = 0; k < 10; ++k) {
    const double a = 2 * M_PI * k / 10;
    ModelViewInput in;
    in.frame = sphereView(Eigen::Vector3d(0.5 * std::sin(a), -0.15, 0.5 * std::cos(a)), r, 0.0015, k, in.pose);
    views.push_back(in);
  }
  return views;
}

}  // namespace

// Every mesher's model.ply, read back with PCL: no NaN vertex, no degenerate or duplicate triangle,
// consistent orientation, every vertex coloured, on the sphere; Poisson and TSDF meshes watertight, GP3 with
// few boundary edges (the cap no view saw is open).
TEST(ModelBuilder, EachMesherWritesAValidColouredMeshOnTheSurface) {
  const double r = 0.04;
  const auto views = sphereViews(r);
  const std::string dir = (std::filesystem::temp_directory_path() / "kinect3d_model_builder_test").string();
  for (const std::string mesher : {"gp3", "poisson", "tsdf"}) {
    ModelBuilderParameters p;
    p.mesher = parseMesherMethod(mesher);
    p.fusion = p.mesher == MesherMethod::kTsdf ? FusionMethod::kTsdf : FusionMethod::kPoints;
    p.fusion_voxel = 0.002f;
    p.poisson_depth = 7;
    BuiltModel model;
    ModelBuilder(p).compute(views, model);
    writeModel(model, dir, {"ply"});
    pcl::PolygonMesh mesh;
    ASSERT_EQ(pcl::io::loadPLYFile(dir + "/model.ply", mesh), 0) << mesher;
    const MeshQuality q = checkMesh(mesh);
    EXPECT_GT(q.triangles, 1000u) << mesher;
    EXPECT_EQ(q.nan_vertices, 0u) << mesher;
    EXPECT_EQ(q.degenerate, 0u) << mesher;
    EXPECT_EQ(q.duplicate, 0u) << mesher;
    EXPECT_EQ(q.inconsistent_edges, 0u) << mesher;
    EXPECT_EQ(q.uncoloured, 0u) << mesher;
    if (mesher == "gp3") {
      EXPECT_LT(q.boundaryFraction(), 0.02) << q.boundary_edges << " of " << q.edges;
    } else {
      EXPECT_TRUE(q.watertight()) << mesher << ": " << q.boundary_edges << " boundary, " << q.non_manifold_edges
                                  << " non-manifold edges";
      // One closed surface, its triangles wound outwards: a positive enclosed volume near the sphere's.
      EXPECT_EQ(q.components, 1u) << mesher;
      pcl::PointCloud<pcl::PointXYZ> xyz;
      pcl::fromPCLPointCloud2(mesh.cloud, xyz);
      double volume = 0;
      for (const auto& t : mesh.polygons) {
        const Eigen::Vector3d a = xyz[t.vertices[0]].getVector3fMap().cast<double>(),
                              b = xyz[t.vertices[1]].getVector3fMap().cast<double>(),
                              c = xyz[t.vertices[2]].getVector3fMap().cast<double>();
        volume += a.dot(b.cross(c)) / 6;
      }
      EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * r * r * r, 0.25 * 4.0 / 3.0 * M_PI * r * r * r) << mesher;
    }
    // On the sphere, facing out, and coloured by side.
    pcl::PointCloud<pcl::PointXYZRGBNormal> v;
    pcl::fromPCLPointCloud2(mesh.cloud, v);
    double sum = 0;
    size_t outward = 0, colour_ok = 0, n = 0;
    for (const auto& x : v) {
      const double e = x.getVector3fMap().cast<double>().norm() - r;
      sum += e * e;
      outward += x.getNormalVector3fMap().dot(x.getVector3fMap()) > 0;
      if (std::abs(x.x) > 0.01f) ++n, colour_ok += (x.x > 0) == (x.r > x.b);
    }
    EXPECT_LT(std::sqrt(sum / v.size()), mesher == "gp3" ? 0.001 : 0.003) << mesher;
    EXPECT_GT(outward, 0.95 * v.size()) << mesher;
    EXPECT_GT(colour_ok, 0.95 * n) << mesher;
  }
  std::filesystem::remove_all(dir);
}

TEST(ModelBuilder, TheTsdfMesherNeedsTsdfFusionAndDepthImages) {
  ModelBuilderParameters p;
  p.mesher = MesherMethod::kTsdf;
  BuiltModel model;
  EXPECT_THROW(ModelBuilder(p).compute(sphereViews(0.04), model), InputError);
  p.fusion = FusionMethod::kTsdf;
  std::vector<ModelViewInput> clouds(1);
  clouds[0].cloud = noisyPlaneView(0.001f, 1);
  EXPECT_THROW(ModelBuilder(p).compute(clouds, model), InputError);
}

TEST(ModelBuilder, MlsReducesNoiseAndTheMeshKeepsVertexColours) {
  // Two views of the same plane; the second view's cloud is expressed in a frame shifted 5 cm in x.
  std::vector<ModelViewInput> views(2);
  views[0].cloud = noisyPlaneView(0.0015f, 1);
  auto shifted = noisyPlaneView(0.0015f, 2);
  for (auto& p : *shifted) p.x -= 0.05f;
  views[1].cloud = shifted;
  views[1].pose(0, 3) = 0.05;  // view 1 -> object undoes the shift
  BuiltModel model;
  ModelBuilderParameters p;
  p.fusion_voxel = 0.001f;
  p.mls_radius = 0.006f;
  ModelBuilder(p).compute(views, model);
  ASSERT_GT(model.fused->size(), 3000u);
  const double before = rmsFromPlane(*model.fused, 0.8f);
  const double after = rmsFromPlane(*model.smoothed, 0.8f);
  EXPECT_LT(after, 0.6 * before) << "fused " << before << " m, MLS " << after << " m";
  // Both views moved into one frame: the fused extent is the original 6 cm, not 11 cm.
  float min_x = 1, max_x = -1;
  for (const auto& p : *model.fused) min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
  EXPECT_LT(max_x - min_x, 0.065f);
  EXPECT_GT(model.triangles(), 2000u);
  pcl::PointCloud<pcl::PointXYZRGB> vertices;
  pcl::fromPCLPointCloud2(model.mesh.cloud, vertices);
  ASSERT_GT(vertices.size(), model.smoothed->size() * 9 / 10);
  EXPECT_EQ(vertices[vertices.size() / 2].r, 200);
  EXPECT_EQ(vertices[vertices.size() / 2].b, 10);
}

// mls_sample_voxels: on a noisy plane (sigma 1.5 mm, 1 mm voxels: the fused points form a shell several
// voxels thick) fitting once per 1.5-voxel cell gives far fewer model points, as close to the plane as fitting
// at every fused point (each fit still sees every neighbour), with the fused points' normal side.
TEST(ModelBuilder, MlsSampleFitsOncePerCellAsWellAsAtEveryPoint) {
  std::vector<ModelViewInput> views(3);
  for (int k = 0; k < 3; ++k) views[k].cloud = noisyPlaneView(0.0015f, 10 + k);
  ModelBuilderParameters p;
  p.fusion_voxel = 0.001f;
  p.mls_radius = 0.006f;
  p.mls_sample_voxels = 0.f;
  BuiltModel every, sampled;
  ModelBuilder(p).compute(views, every);
  p.mls_sample_voxels = 1.5f;
  ModelBuilder(p).compute(views, sampled);
  ASSERT_GT(every.smoothed->size(), 3000u);
  EXPECT_LT(sampled.smoothed->size(), every.smoothed->size() * 3 / 4);
  EXPECT_GT(sampled.smoothed->size(), 1200u);  // 60 x 60 mm: at least one point per 1.5 mm cell it crosses
  const double fused = rmsFromPlane(*every.fused, 0.8f);
  const double all = rmsFromPlane(*every.smoothed, 0.8f), some = rmsFromPlane(*sampled.smoothed, 0.8f);
  EXPECT_LT(all, 0.6 * fused);
  EXPECT_LT(some, 1.1 * all) << "every point " << all << " m, sampled " << some << " m";
  for (const ViewPoint& q : *sampled.smoothed) ASSERT_LT(q.normal_z, 0.f) << "normal turned away from the views";
  EXPECT_GT(sampled.triangles(), 1500u);
}

// Threads do not change the model: PCL's MLS threads hand their fits back in the order they finish, and GP3
// meshes in point order, so the points are put back in the fused order. Two threads, twice, give the
// points and triangles of one thread. points_ready sees the final points once, before the mesh is made.
TEST(ModelBuilder, TwoThreadsGiveTheModelOfOneThread) {
  const auto views = sphereViews(0.04);
  ModelBuilderParameters p;
  p.fusion_voxel = 0.001f;
  p.threads = 1;
  BuiltModel one;
  ModelBuilder(p).compute(views, one);
  ASSERT_GT(one.smoothed->size(), 3000u);  // several of MLS's 1000-point chunks
  p.threads = 2;
  for (int run = 0; run < 2; ++run) {
    BuiltModel two;
    int calls = 0;
    size_t triangles_then = 1;
    ViewCloud::ConstPtr seen;
    ModelBuilder(p).compute(views, two, [&](ViewCloud::ConstPtr points) {
      ++calls;
      seen = points;
      triangles_then = two.mesh.polygons.size();
    });
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(seen, ViewCloud::ConstPtr(two.smoothed));
    EXPECT_EQ(triangles_then, 0u) << "points_ready came after the meshing";
    ASSERT_EQ(two.smoothed->size(), one.smoothed->size());
    for (size_t i = 0; i < one.smoothed->size(); ++i) {
      ASSERT_EQ((*two.smoothed)[i].getVector3fMap(), (*one.smoothed)[i].getVector3fMap()) << "point " << i;
      ASSERT_EQ((*two.smoothed)[i].getNormalVector3fMap(), (*one.smoothed)[i].getNormalVector3fMap()) << i;
    }
    ASSERT_EQ(two.mesh.polygons.size(), one.mesh.polygons.size());
    for (size_t t = 0; t < one.mesh.polygons.size(); ++t)
      ASSERT_EQ(two.mesh.polygons[t].vertices, one.mesh.polygons[t].vertices) << "triangle " << t;
    EXPECT_EQ(two.mesh.cloud.data, one.mesh.cloud.data);
  }
}

// The weighted MLS (mls_weighted, weighted_mls.h): with many views of a noisy plane (sigma 1.5 mm, 1 mm voxels)
// the fused voxels form a shell several voxels thick whose outer voxels hold a reading or two; weighted by their
// readings the fit is that of every reading, so 24 views give a flatter model than 4, and flatter than the
// unweighted fit of the same 24 views (pcl::MovingLeastSquares), in which the shell's weak voxels count as much
// as the strong ones.
TEST(ModelBuilder, WeightedMlsImprovesWithTheViewsAndBeatsTheUnweightedFit) {
  std::vector<ModelViewInput> views(24);
  for (int k = 0; k < 24; ++k) views[k].cloud = noisyPlaneView(0.0015f, 40 + k);
  const std::vector<ModelViewInput> few(views.begin(), views.begin() + 4);
  ModelBuilderParameters p;
  p.fusion_voxel = 0.001f;
  p.mls_radius = 0.006f;
  p.min_confidence = 0.f;
  p.max_hole_edges = 0;  // the mesh is not under test
  BuiltModel many_weighted, few_weighted, many_plain;
  ModelBuilder(p).compute(views, many_weighted);
  ModelBuilder(p).compute(few, few_weighted);
  p.mls_weighted = false;
  ModelBuilder(p).compute(views, many_plain);
  // Away from the patch's border (one-sided fits there).
  auto inner = [](const ViewCloud& c) {
    ViewCloud out;
    for (const ViewPoint& q : c)
      if (std::abs(q.x) < 0.022f && std::abs(q.y) < 0.022f) out.push_back(q);
    return out;
  };
  const double w24 = rmsFromPlane(inner(*many_weighted.smoothed), 0.8f);
  const double w4 = rmsFromPlane(inner(*few_weighted.smoothed), 0.8f);
  const double u24 = rmsFromPlane(inner(*many_plain.smoothed), 0.8f);
  // Measured: 0.106 mm (24 views, weighted), 0.158 mm (4 views), 0.156 mm (24 views, unweighted: no better
  // than 4 views weighted).
  EXPECT_LT(w24, 0.8 * w4) << "24 views " << w24 << " m, 4 views " << w4 << " m";
  EXPECT_LT(w24, 0.8 * u24) << "weighted " << w24 << " m, unweighted " << u24 << " m";
}

TEST(ModelBuilder, NoPointsIsAClearError) {
  std::vector<ModelViewInput> views(1);
  views[0].cloud = pcl::make_shared<ViewCloud>();
  BuiltModel model;
  EXPECT_THROW(ModelBuilder().compute(views, model), InputError);
}

}  // namespace kinect3d
