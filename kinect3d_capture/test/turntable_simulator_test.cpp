#include "kinect3d_capture/turntable_simulator.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_test/shared_data.h"

namespace {

using kinect3d::DepthSensorType;
using kinect3d::TriangleMesh;
using kinect3d::TurntableSimulator;
using kinect3d::TurntableSimulatorParams;

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f closestOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Exact point-to-surface distance through a KD-tree over the mesh vertices: any surface point within
/// `max_distance` of p lies on a triangle one of whose vertices is within max_edge + max_distance of p.
class SurfaceDistance {
 public:
  SurfaceDistance(const TriangleMesh& mesh, float max_distance) : mesh_(mesh), incident_(mesh.vertices.size()) {
    cloud_.reset(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& v : mesh.vertices) cloud_->emplace_back(v.x(), v.y(), v.z());
    tree_.setInputCloud(cloud_);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) incident_[mesh.triangles[t][k]].push_back(static_cast<int>(t));
    }
    radius_ = mesh.maxEdgeLength() + max_distance;
  }
  /// Distance to the surface, or +inf when it is farther than the radius the search covers.
  float operator()(const Eigen::Vector3f& p) const {
    std::vector<int> idx;
    std::vector<float> sq;
    float best = std::numeric_limits<float>::infinity();
    if (tree_.radiusSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), radius_, idx, sq) <= 0) return best;
    for (int i : idx) {
      for (int t : incident_[i]) {
        const auto& tri = mesh_.triangles[t];
        best = std::min(
            best,
            (closestOnTriangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]) - p).norm());
      }
    }
    return best;
  }

 private:
  const TriangleMesh& mesh_;
  std::vector<std::vector<int>> incident_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
  float radius_ = 0.0f;
};

TurntableSimulatorParams paramsFor(DepthSensorType sensor, int views) {
  TurntableSimulatorParams p;
  p.sensor = sensor;
  p.views = views;
  p.distance = 0.8;
  p.seed = 7;
  return p;
}

/// Checks, for every view of a scan written to disk, that the back-projected object pixels (moved into
/// the object frame with poses.txt) lie on reference.ply. In-process float depth is exact; the views
/// folder's 16-bit mm depth can be off by 0.5 mm along the ray.
void expectIdealScanOnReference(const std::string& object) {
  const TurntableSimulator sim(kinect3d::makeBuiltinObject(object), paramsFor(DepthSensorType::kIdeal, 24));
  const std::string dir = kinect3d_test::scratchDir("sim_ideal_" + object);
  const auto summary = kinect3d::writeSimulatedScan(sim, dir);
  ASSERT_EQ(summary.views, 24u);

  const kinect3d::ViewsFolder folder(dir);
  ASSERT_TRUE(folder.hasPoses());
  ASSERT_FALSE(folder.referencePath().empty());
  const TriangleMesh reference = kinect3d::loadMesh(folder.referencePath());
  ASSERT_EQ(reference.triangles.size(), sim.referenceMesh().triangles.size());
  const SurfaceDistance distance(reference, 0.002f);
  EXPECT_TRUE(folder.poses()[0].pose.isApprox(Eigen::Isometry3d::Identity(), 1e-12));

  float worst_exact = 0.0f, worst_mm = 0.0f, worst_mm_bound_excess = -1.0f;
  size_t points = 0;
  for (size_t i = 0; i < folder.size(); ++i) {
    const Eigen::Isometry3f pose = folder.poses()[i].pose.cast<float>();
    const kinect3d::SimulatedView view = sim.renderView(i);
    const cv::Mat gt_mask = kinect3d::readSingleChannelImage(dir + "/gt_mask/" + folder.name(i) + ".png");
    const kinect3d::RGBDFrame stored = folder.read(i);
    ASSERT_GT(cv::countNonZero(gt_mask), 1000) << "view " << i;
    for (int v = 0; v < gt_mask.rows; ++v) {
      for (int u = 0; u < gt_mask.cols; ++u) {
        if (!gt_mask.at<uint8_t>(v, u)) continue;
        const float z = view.frame.depth.at<float>(v, u);
        ASSERT_FALSE(std::isnan(z)) << "object pixel without ideal depth, view " << i;
        const Eigen::Vector3f ray = sim.intrinsics().backProject(u, v, 1.0f);
        worst_exact = std::max(worst_exact, distance(pose * (ray * z)));
        const float z_mm = stored.depth.at<float>(v, u);
        const float d_mm = distance(pose * (ray * z_mm));
        worst_mm = std::max(worst_mm, d_mm);
        worst_mm_bound_excess = std::max(worst_mm_bound_excess, d_mm - 0.0005f * ray.norm() - 1e-5f);
        ++points;
      }
    }
  }
  std::cout << object << ": " << points << " object points, worst distance to reference.ply " << worst_exact * 1e3
            << " mm (float depth), " << worst_mm * 1e3 << " mm (16-bit mm PNG depth)\n";
  EXPECT_LT(worst_exact, 0.0005f);
  EXPECT_LE(worst_mm_bound_excess, 0.0f) << "PNG depth off by more than its 0.5 mm rounding";
}

TEST(TurntableSimulator, IdealSensor_BoxViewsBackProjectOntoReference) { expectIdealScanOnReference("box"); }

TEST(TurntableSimulator, IdealSensor_MugViewsBackProjectOntoReference) { expectIdealScanOnReference("mug"); }

TEST(TurntableSimulator, Kinect1_NoiseStdMatchesModelAndHoleFractionAt0_8m) {
  const TurntableSimulator sim(kinect3d::makeBiscuitBox(), paramsFor(DepthSensorType::kKinect1, 8));
  double sum = 0, sum_sq = 0, model_sq = 0, holes = 0, object_holes = 0;
  size_t n = 0;
  for (size_t i = 0; i < sim.size(); ++i) {
    const kinect3d::RenderedImage ideal = sim.renderIdeal(i);
    const kinect3d::SimulatedView view = sim.renderView(i);
    // Away from edges (lateral noise, edge drop-outs) and grazing angles.
    cv::Mat interior;
    cv::erode(view.gt_mask, interior, cv::Mat(), cv::Point(-1, -1), 4);
    for (int v = 0; v < interior.rows; ++v) {
      for (int u = 0; u < interior.cols; ++u) {
        if (!interior.at<uint8_t>(v, u) || ideal.cos_incidence.at<float>(v, u) < 0.5f) continue;
        const double z = ideal.depth.at<float>(v, u), measured = view.frame.depth.at<float>(v, u);
        if (std::isnan(measured)) continue;
        const double e = measured - z;
        sum += e;
        sum_sq += e * e;
        const double sigma = kinect3d::kinect1AxialSigma(z, std::acos(ideal.cos_incidence.at<float>(v, u)));
        model_sq += sigma * sigma;
        ++n;
      }
    }
    holes += kinect3d::holeFraction(view.frame.depth) / sim.size();
    int object_nan = 0;
    for (int v = 0; v < view.gt_mask.rows; ++v) {
      for (int u = 0; u < view.gt_mask.cols; ++u) {
        object_nan += view.gt_mask.at<uint8_t>(v, u) && std::isnan(view.frame.depth.at<float>(v, u));
      }
    }
    object_holes += static_cast<double>(object_nan) / cv::countNonZero(view.gt_mask) / sim.size();
  }
  ASSERT_GT(n, 10000u);
  const double mean = sum / n, std_dev = std::sqrt(sum_sq / n - mean * mean), model = std::sqrt(model_sq / n);
  std::cout << "kinect1 at 0.8 m: error std " << std_dev * 1e3 << " mm, model sigma " << model * 1e3 << " mm (ratio "
            << std_dev / model << "), bias " << mean * 1e3 << " mm, hole fraction " << holes * 100 << "% (object "
            << object_holes * 100 << "%)\n";
  EXPECT_NEAR(std_dev / model, 1.0, 0.3);
  EXPECT_LT(std::abs(mean), 0.3 * model) << "noise should be unbiased";
  // Whole image (registration border, shadows, drop-outs) and the object alone (shadows cast on it,
  // drop-outs at its edges and grazing faces).
  EXPECT_GE(holes, 0.02);
  EXPECT_LE(holes, 0.15);
  EXPECT_GE(object_holes, 0.02);
  EXPECT_LE(object_holes, 0.15);
}

TEST(TurntableSimulator, Kinect1_ShadowsFallOnTheSideAwayFromTheProjector) {
  // The projector is at +x: background next to the object's left (-x) edge is shadowed, the right is not.
  const TurntableSimulator sim(kinect3d::makeBiscuitBox(), paramsFor(DepthSensorType::kKinect1, 4));
  int left_holes = 0, right_holes = 0;
  for (size_t i = 0; i < sim.size(); ++i) {
    const kinect3d::SimulatedView view = sim.renderView(i);
    for (int v = 0; v < view.gt_mask.rows; ++v) {
      const uint8_t* m = view.gt_mask.ptr<uint8_t>(v);
      int first = -1, last = -1;
      for (int u = 0; u < view.gt_mask.cols; ++u) {
        if (m[u]) {
          if (first < 0) first = u;
          last = u;
        }
      }
      if (first < 12 || last < 0 || last > view.gt_mask.cols - 12) continue;
      for (int k = 2; k < 8; ++k) {  // just outside the object, past the edge jitter
        left_holes += std::isnan(view.frame.depth.at<float>(v, first - k));
        right_holes += std::isnan(view.frame.depth.at<float>(v, last + k));
      }
    }
  }
  EXPECT_GT(left_holes, 5 * std::max(1, right_holes)) << "left " << left_holes << ", right " << right_holes;
}

TEST(TurntableSimulator, Kinect2_ResolutionNoiseAndFlyingPixels) {
  const TurntableSimulator sim(kinect3d::makeBiscuitBox(), paramsFor(DepthSensorType::kKinect2, 4));
  ASSERT_EQ(sim.intrinsics().width, 512);
  ASSERT_EQ(sim.intrinsics().height, 424);
  double sum_sq = 0, model_sq = 0;
  size_t n = 0, flying = 0;
  for (size_t i = 0; i < sim.size(); ++i) {
    const kinect3d::RenderedImage ideal = sim.renderIdeal(i);
    const kinect3d::SimulatedView view = sim.renderView(i);
    ASSERT_EQ(view.frame.rgb.cols, 512);
    ASSERT_EQ(view.frame.rgb.rows, 424);
    cv::Mat interior, lo, hi;
    cv::erode(view.gt_mask, interior, cv::Mat(), cv::Point(-1, -1), 3);
    cv::Mat depth0 = ideal.depth.clone();
    cv::patchNaNs(depth0, 10.0);
    cv::erode(depth0, lo, cv::Mat());
    cv::dilate(depth0, hi, cv::Mat());
    for (int v = 0; v < interior.rows; ++v) {
      for (int u = 0; u < interior.cols; ++u) {
        const float z = ideal.depth.at<float>(v, u), measured = view.frame.depth.at<float>(v, u);
        if (std::isnan(measured) || std::isnan(z)) continue;
        // A flying pixel sits well between the near and far surface of its neighbourhood.
        if (hi.at<float>(v, u) - lo.at<float>(v, u) > 0.05f && measured > lo.at<float>(v, u) + 0.02f &&
            measured < hi.at<float>(v, u) - 0.02f) {
          ++flying;
        }
        if (!interior.at<uint8_t>(v, u) || ideal.cos_incidence.at<float>(v, u) < 0.5f) continue;
        sum_sq += (measured - z) * (measured - z);
        const double sigma = kinect3d::kinect2AxialSigma(z, std::acos(ideal.cos_incidence.at<float>(v, u)));
        model_sq += sigma * sigma;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 1000u);
  std::cout << "kinect2 at 0.8 m: error rms " << std::sqrt(sum_sq / n) * 1e3 << " mm, model "
            << std::sqrt(model_sq / n) * 1e3 << " mm, flying pixels " << flying << "\n";
  EXPECT_NEAR(std::sqrt(sum_sq / model_sq), 1.0, 0.3);
  EXPECT_GT(flying, 100u);
}

TEST(TurntableSimulator, SameSeedSameImages_OtherSeedOtherNoise) {
  auto params = paramsFor(DepthSensorType::kKinect1, 6);
  const TurntableSimulator a(kinect3d::makeMug(), params), b(kinect3d::makeMug(), params);
  params.seed = 8;
  const TurntableSimulator c(kinect3d::makeMug(), params);
  const auto va = a.renderView(3), vb = b.renderView(3), vc = c.renderView(3);
  auto same = [](const cv::Mat& x, const cv::Mat& y) {
    cv::Mat xx = x.clone(), yy = y.clone();
    if (x.type() == CV_32FC1) {
      cv::patchNaNs(xx, -1.0);
      cv::patchNaNs(yy, -1.0);
    }
    return cv::norm(xx, yy, cv::NORM_INF) == 0.0;
  };
  EXPECT_TRUE(same(va.frame.depth, vb.frame.depth));
  EXPECT_TRUE(same(va.frame.rgb, vb.frame.rgb));
  EXPECT_FALSE(same(va.frame.depth, vc.frame.depth));
  EXPECT_TRUE(same(va.gt_mask, vc.gt_mask)) << "the seed changes noise, not geometry";
}

TEST(TurntableSimulator, PosesTurnEvenlyAroundOneAxisInTheChosenDirection) {
  auto params = paramsFor(DepthSensorType::kIdeal, 12);
  params.elevation_deg = 30.0;
  const TurntableSimulator ccw(kinect3d::makeBiscuitBox(), params);
  params.clockwise = true;
  const TurntableSimulator cw(kinect3d::makeBiscuitBox(), params);
  const Eigen::AngleAxisd first(ccw.groundTruthPose(1).rotation());
  EXPECT_NEAR(first.angle() * 180.0 / M_PI, 30.0, 1e-9);
  for (size_t i = 1; i < ccw.size(); ++i) {
    const Eigen::Isometry3d step = ccw.groundTruthPose(i - 1).inverse() * ccw.groundTruthPose(i);
    const Eigen::AngleAxisd aa(step.rotation());
    EXPECT_NEAR(aa.angle() * 180.0 / M_PI, 30.0, 1e-9);
    EXPECT_NEAR(std::abs(aa.axis().dot(first.axis())), 1.0, 1e-9);
  }
  // Clockwise turns the other way about the same axis.
  const Eigen::AngleAxisd cw_first(cw.groundTruthPose(1).rotation());
  EXPECT_NEAR(cw_first.axis().dot(first.axis()), -1.0, 1e-9);
}

TEST(TurntableSimulator, BuiltinObjects_PrintsAreNotGreen_PlainCylinderHasNoTexture) {
  for (const std::string name : {"box", "mug", "cylinder", "plain-cylinder"}) {
    const TurntableSimulator sim(kinect3d::makeBuiltinObject(name), paramsFor(DepthSensorType::kIdeal, 4));
    const auto view = sim.renderView(0);
    cv::Mat hsv;
    cv::cvtColor(view.frame.rgb, hsv, cv::COLOR_RGB2HSV);
    int green = 0;
    std::vector<cv::Vec3b> colors;
    for (int v = 0; v < hsv.rows; ++v) {
      for (int u = 0; u < hsv.cols; ++u) {
        if (!view.gt_mask.at<uint8_t>(v, u)) continue;
        const cv::Vec3b h = hsv.at<cv::Vec3b>(v, u);
        if (h[0] > 40 && h[0] < 85 && h[1] > 80) ++green;  // OpenCV hue 0-180
      }
    }
    EXPECT_LT(green, cv::countNonZero(view.gt_mask) / 200) << name << " has green object pixels";
    // What registration needs from the texture: SIFT keypoints on the object (not on its outline).
    cv::Mat interior;
    cv::erode(view.gt_mask, interior, cv::Mat(), cv::Point(-1, -1), 4);
    std::vector<cv::KeyPoint> keypoints;
    cv::SIFT::create()->detect(view.frame.rgb, keypoints, interior);
    if (name == "plain-cylinder") {
      EXPECT_LT(keypoints.size(), 10u) << "plain cylinder must be textureless";
    } else {
      EXPECT_GT(keypoints.size(), 40u) << name << " needs texture detail for SIFT";
    }
    std::cout << name << ": " << keypoints.size() << " SIFT keypoints inside the object\n";
  }
  EXPECT_FALSE(kinect3d::makePlainCylinder().hasTexture());
  EXPECT_THROW(kinect3d::makeBuiltinObject("teapot"), kinect3d::InputError);
}

/// SIFT keypoints inside the object (the mask eroded, so the outline does not count).
size_t objectKeypoints(const kinect3d::SimulatedView& view) {
  cv::Mat interior;
  cv::erode(view.gt_mask, interior, cv::Mat(), cv::Point(-1, -1), 4);
  std::vector<cv::KeyPoint> keypoints;
  cv::SIFT::create()->detect(view.frame.rgb, keypoints, interior);
  return keypoints.size();
}

TEST(TurntableSimulator, PlainRendersAnyObjectUntexturedWithTheSameGeometry) {
  // A textured built-in (its own print) and a colourless mesh (which would get the procedural print).
  TriangleMesh colourless = kinect3d::makeBiscuitBox();
  colourless.texture.release();
  colourless.corner_uvs.clear();
  for (const TriangleMesh& mesh : {kinect3d::makeBiscuitBox(), colourless}) {
    auto params = paramsFor(DepthSensorType::kIdeal, 8);
    const TurntableSimulator textured(mesh, params);
    params.plain = true;
    const TurntableSimulator plain(mesh, params);
    EXPECT_TRUE(textured.referenceMesh().hasTexture());
    EXPECT_FALSE(plain.referenceMesh().hasTexture());
    EXPECT_FALSE(plain.referenceMesh().hasVertexColors());
    for (size_t i : {0u, 3u}) {
      const auto a = textured.renderView(i), b = plain.renderView(i);
      // Plain leaves SIFT only the few corners where the box's differently shaded faces meet.
      const size_t textured_keypoints = objectKeypoints(a), plain_keypoints = objectKeypoints(b);
      EXPECT_GT(textured_keypoints, 40u) << "view " << i;
      EXPECT_LT(plain_keypoints, 20u) << "view " << i;
      EXPECT_LT(plain_keypoints * 5, textured_keypoints) << "view " << i;
      std::cout << "view " << i << ": " << textured_keypoints << " SIFT keypoints textured, " << plain_keypoints
                << " plain\n";
      // Same surface, same poses: identical masks and depth.
      EXPECT_EQ(cv::countNonZero(a.gt_mask != b.gt_mask), 0) << "view " << i;
      EXPECT_EQ(cv::norm(a.frame.depth, b.frame.depth, cv::NORM_INF), 0.0) << "view " << i;
      EXPECT_TRUE(a.pose.isApprox(b.pose));
      // One colour: within the mask the chromaticity barely varies (only the shading changes brightness).
      cv::Mat rgb;
      b.frame.rgb.convertTo(rgb, CV_32FC3);
      std::vector<cv::Mat> ch;
      cv::split(rgb, ch);
      const cv::Mat sum = ch[0] + ch[1] + ch[2] + 1.0f;
      cv::Scalar mean, stddev;
      cv::meanStdDev(ch[0] / sum, mean, stddev, b.gt_mask);
      EXPECT_LT(stddev[0], 0.02) << "view " << i;
    }
  }
}

TEST(TurntableSimulator, SharedMeshesLoadAndRender) {
  KINECT3D_REQUIRE_SHARED_DATA("meshes/bun_zipper.ply");
  const TriangleMesh bunny = kinect3d::loadMesh(kinect3d_test::sharedData("meshes/bun_zipper.ply"));
  EXPECT_EQ(bunny.vertices.size(), 35947u);
  EXPECT_GT(bunny.triangles.size(), 60000u);
  Eigen::Vector3f lo, hi;
  bunny.bounds(&lo, &hi);
  EXPECT_NEAR((hi - lo).maxCoeff(), 0.155, 0.01);  // metres

  const TriangleMesh dragon = kinect3d::loadMesh(kinect3d_test::sharedData("meshes/dragon_vrip_res4.obj"));
  EXPECT_EQ(dragon.vertices.size(), 5205u);
  EXPECT_GT(dragon.triangles.size(), 10000u);

  const TriangleMesh ape = kinect3d::loadMesh(kinect3d_test::sharedData("meshes/linemod/obj_000001.ply"), 0.001);
  ape.bounds(&lo, &hi);
  EXPECT_GT((hi - lo).maxCoeff(), 0.05);
  EXPECT_LT((hi - lo).maxCoeff(), 0.3);

  auto params = paramsFor(DepthSensorType::kKinect1, 4);
  params.up_axis = "y";
  const TurntableSimulator sim(bunny, params);
  const auto view = sim.renderView(1);
  EXPECT_GT(cv::countNonZero(view.gt_mask), 3000);
  EXPECT_TRUE(sim.referenceMesh().hasTexture()) << "a mesh without colours gets the procedural print";

  EXPECT_THROW(kinect3d::loadMesh(kinect3d_test::sharedData("meshes/bun_zipper_README")), kinect3d::InputError);
  EXPECT_THROW(kinect3d::loadMesh("/nonexistent/mesh.ply"), kinect3d::InputError);
}

TEST(TurntableSimulator, WritesAViewsFolderWithGroundTruthMasksApart) {
  const TurntableSimulator sim(kinect3d::makeMug(), paramsFor(DepthSensorType::kKinect1, 3));
  const std::string dir = kinect3d_test::scratchDir("sim_folder");
  size_t called = 0;
  const auto summary = kinect3d::writeSimulatedScan(
      sim, dir, [&](const kinect3d::SimulatedView& v) { EXPECT_EQ(v.frame.view_id, called++); });
  EXPECT_EQ(called, 3u);
  namespace fs = std::filesystem;
  for (const char* item :
       {"camera.yaml", "rgb/000002.png", "depth/000002.png", "gt_mask/000002.png", "poses.txt", "reference.ply"}) {
    EXPECT_TRUE(fs::exists(fs::path(dir) / item)) << item;
  }
  EXPECT_FALSE(fs::exists(fs::path(dir) / "mask")) << "ground truth must not pose as a segmentation";
  const kinect3d::ViewsFolder folder(dir);
  EXPECT_EQ(folder.size(), 3u);
  EXPECT_FALSE(folder.read(0).hasMask());
  EXPECT_GT(summary.mean_hole_fraction, 0.0);
  EXPECT_GT(summary.min_depth, 0.4);
}

}  // namespace
