#include "kinect3d_modeling/model_evaluation.h"

#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_test/shared_data.h"

namespace kinect3d {
namespace {

// A 10 cm square in the z = 0 plane, two triangles.
TriangleMesh square() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {0.1f, 0, 0}, {0.1f, 0.1f, 0}, {0, 0.1f, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

ViewCloud pointsAbove(float height, int n, float extent = 0.1f) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, extent);
  ViewCloud c;
  for (int i = 0; i < n; ++i) {
    ViewPoint p;
    p.x = u(rng), p.y = u(rng), p.z = height;
    c.push_back(p);
  }
  return c;
}

}  // namespace

TEST(ModelEvaluation, RmseEqualsAKnownOffsetFromTheSurface) {
  ModelEvaluation e;
  ModelEvaluator().compute(pointsAbove(0.001f, 5000), square(), e);
  EXPECT_NEAR(e.rmse_mm, 1.0, 0.05);  // dense sampling: the nearest surface sample is ~1 mm away
  EXPECT_NEAR(e.median_mm, 1.0, 0.05);
  EXPECT_GT(e.completeness, 0.95);  // points everywhere within 2 mm of the square
  EXPECT_EQ(e.sampled, 5000u);
}

TEST(ModelEvaluation, SignedErrorTellsPointsInsideFromPointsOutside) {
  // The square's triangles wind counter-clockwise seen from +z: +z is outside. The unsigned figures of points
  // 0.4 mm above and 0.4 mm below are the same; the signed mean and median have the offset's sign.
  for (const float offset : {0.0004f, -0.0004f}) {
    ModelEvaluation e;
    ModelEvaluator().compute(pointsAbove(offset, 4000), square(), e);
    EXPECT_NEAR(e.signed_mean_mm, 1000.0 * offset, 0.01) << offset;
    EXPECT_NEAR(e.signed_median_mm, 1000.0 * offset, 0.01) << offset;
    EXPECT_NEAR(e.signed_rms_mm, 0.4, 0.01) << offset;
    EXPECT_GT(e.rmse_mm, 0.4);  // the nearest sample is beside the foot of the perpendicular: the floor adds
  }
  // A model whose normals face -z says -z is its outside: the same points 0.4 mm above read inside.
  ViewCloud flipped = pointsAbove(0.0004f, 4000);
  for (ViewPoint& p : flipped) p.normal_z = -1.f;
  ModelEvaluation e;
  ModelEvaluator().compute(flipped, square(), e);
  EXPECT_NEAR(e.signed_mean_mm, -0.4, 0.01);
  // A point reference has no normal: no signed figure.
  TriangleMesh points = square();
  points.triangles.clear();
  ModelEvaluator().compute(pointsAbove(0.0004f, 100), points, e);
  EXPECT_TRUE(std::isnan(e.signed_mean_mm));
}

TEST(ModelEvaluation, ExactSurfacePointsHaveSubMillimetreErrorAndPartialModelsLowCompleteness) {
  ModelEvaluation e;
  ModelEvaluator().compute(pointsAbove(0.f, 3000, 0.05f), square(), e);  // a quarter of the square
  EXPECT_LT(e.rmse_mm, 0.3);
  EXPECT_NEAR(e.completeness, 0.25, 0.06);
}

TEST(ModelEvaluation, BuiltinBoxSurfaceAgainstItselfIsNearZero) {
  const TriangleMesh box = makeBiscuitBox();
  ViewCloud model;
  for (const Eigen::Vector3f& v : box.vertices) {
    ViewPoint p;
    p.x = v.x(), p.y = v.y(), p.z = v.z();
    model.push_back(p);
  }
  ModelEvaluation e;
  ModelEvaluator().compute(model, box, e);
  EXPECT_LT(e.rmse_mm, 1e-3);
}

TEST(ModelEvaluation, EmptyInputsAreRejected) {
  ModelEvaluation e;
  EXPECT_THROW(ModelEvaluator().compute(ViewCloud(), square(), e), InputError);
  EXPECT_THROW(ModelEvaluator().compute(pointsAbove(0, 10), TriangleMesh(), e), InputError);
}

}  // namespace kinect3d

namespace kinect3d {

TEST(ModelEvaluation, FScoresAndMediansOfAKnownOffset) {
  // Every model point 1.5 mm above the square: all within 2 mm, none within 1 mm, both ways.
  ModelEvaluation e;
  ModelEvaluator().compute(pointsAbove(0.0015f, 20000), square(), e);
  ASSERT_EQ(e.fscores.size(), 2u);
  EXPECT_NEAR(e.accuracy_mm, 1.5, 0.05);
  EXPECT_NEAR(e.completeness_median_mm, 1.5, 0.1);
  EXPECT_EQ(e.fscores[0].threshold_mm, 1.0);
  EXPECT_LT(e.fscores[0].fscore, 0.01);
  EXPECT_GT(e.fscores[1].precision, 0.99);
  EXPECT_GT(e.fscores[1].recall, 0.97);
  EXPECT_GT(e.fscores[1].fscore, 0.98);
}

TEST(ModelEvaluation, AModelDisplacedByAKnownMotionAlignsBackToZeroError) {
  // The bunny's scanned points (no symmetry for geometry-only alignment to confuse), half of them moved
  // 25 degrees and 4 cm away; the model's points are among the reference's points.
  const std::string path = kinect3d_test::sharedData("meshes/bun_zipper.ply");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: meshes/bun_zipper.ply";
  const TriangleMesh bunny = loadMesh(path);
  Eigen::Isometry3f motion = Eigen::Isometry3f::Identity();
  motion.linear() = Eigen::AngleAxisf(0.44f, Eigen::Vector3f(0.3f, 0.5f, 0.8f).normalized()).toRotationMatrix();
  motion.translation() = Eigen::Vector3f(0.03f, -0.02f, 0.015f);
  ViewCloud model;
  TriangleMesh reference;  // every second scanned point; the model is every second of those
  for (size_t i = 0; i < bunny.vertices.size(); i += 2) reference.vertices.push_back(bunny.vertices[i]);
  for (size_t i = 0; i < reference.vertices.size(); i += 2) {
    const Eigen::Vector3f p = motion * reference.vertices[i];
    ViewPoint q;
    q.x = p.x(), q.y = p.y(), q.z = p.z();
    model.push_back(q);
  }

  ModelEvaluation unaligned;
  ModelEvaluator().compute(model, reference, unaligned);
  EXPECT_GT(unaligned.rmse_mm, 10.0);

  ModelEvaluationParameters params;
  params.align = true;
  params.repetitions = 1;
  ModelEvaluation e;
  ModelEvaluator(params).compute(model, reference, e);
  EXPECT_TRUE(e.aligned) << e.status;
  EXPECT_EQ(e.trial_rmse_mm.size(), 1u);
  EXPECT_LT(e.rmse_mm, 0.01);
  EXPECT_GT(e.fscores[0].precision, 0.999);
  // The recovered transform undoes the motion.
  const Eigen::Matrix4d residual = e.alignment * motion.matrix().cast<double>();
  EXPECT_LT((residual - Eigen::Matrix4d::Identity()).norm(), 1e-3);
}

TEST(ModelEvaluation, MeanPointSpacingOfARegularGrid) {
  TriangleMesh grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid.vertices.emplace_back(0.002f * i, 0.002f * j, 0.f);
  EXPECT_NEAR(meanPointSpacing(grid), 0.002, 1e-6);
}

}  // namespace kinect3d

namespace kinect3d {
namespace {

// Points on the box's surface moved along their face normal by `noise(x)`; the faces are the reference's.
ViewCloud boxSurfaceWith(const TriangleMesh& box, const std::function<double(const Eigen::Vector3f&)>& offset) {
  const std::vector<Eigen::Vector3f> samples = sampleMeshSurface(box, 2e5, 5);
  ViewCloud model;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& v : box.vertices) centre += v;
  centre /= static_cast<float>(box.vertices.size());
  for (const Eigen::Vector3f& s : samples) {
    // The box is axis-aligned: the face normal is the axis along which the point is farthest out.
    const Eigen::Vector3f r = s - centre;
    Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
    for (const Eigen::Vector3f& v : box.vertices) lo = lo.cwiseMin(v - centre), hi = hi.cwiseMax(v - centre);
    Eigen::Index axis = 0;
    (r.cwiseQuotient(hi - lo).cwiseAbs()).maxCoeff(&axis);
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
    n[axis] = r[axis] > 0 ? 1.f : -1.f;
    const Eigen::Vector3f p = s + static_cast<float>(offset(s)) * n;
    ViewPoint q;
    q.x = p.x(), q.y = p.y(), q.z = p.z();
    model.push_back(q);
  }
  return model;
}

}  // namespace

TEST(PlaneFlatness, FindsTheBoxFacesAndMeasuresTheirNoise) {
  const TriangleMesh box = makeBiscuitBox();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const PlaneFlatness exact = planeFlatness(boxSurfaceWith(box, [](const Eigen::Vector3f&) { return 0.0; }), box);
  const PlaneFlatness noisy =
      planeFlatness(boxSurfaceWith(box, [&](const Eigen::Vector3f&) { return noise(rng); }), box);
  EXPECT_EQ(exact.faces.size(), 6u);  // a box has six faces
  EXPECT_LT(exact.rms_mm, 0.05);
  EXPECT_NEAR(noisy.rms_mm, 0.5, 0.05);  // sigma 0.5 mm along the normals
  EXPECT_NEAR(noisy.rms_to_reference_mm, 0.5, 0.05);
  for (const FaceFlatness& f : noisy.faces) EXPECT_GT(f.model_points, 50u);
}

TEST(PlaneFlatness, AnOffsetIsNotFlatnessButABowIs) {
  const TriangleMesh box = makeBiscuitBox();
  // Every face 1 mm out: still flat, 1 mm from the reference planes.
  const PlaneFlatness offset = planeFlatness(boxSurfaceWith(box, [](const Eigen::Vector3f&) { return 0.001; }), box);
  EXPECT_LT(offset.rms_mm, 0.05);
  EXPECT_NEAR(offset.rms_to_reference_mm, 1.0, 0.05);
  // A 2 mm ripple across every face: RMS ~ 2 / sqrt(2) mm about the fitted plane.
  const PlaneFlatness bowed = planeFlatness(
      boxSurfaceWith(
          box, [](const Eigen::Vector3f& p) { return 0.002 * std::sin(2 * M_PI * (p.x() + p.y() + p.z()) / 0.03); }),
      box);
  EXPECT_GT(bowed.rms_mm, 1.2);
  EXPECT_LT(bowed.rms_mm, 1.5);
}

TEST(PlaneFlatness, EmptyInputsAreRejected) {
  ViewCloud one;
  one.push_back(ViewPoint());
  EXPECT_THROW(planeFlatness(ViewCloud(), makeBiscuitBox()), InputError);
  EXPECT_THROW(planeFlatness(one, TriangleMesh()), InputError);
}

}  // namespace kinect3d
