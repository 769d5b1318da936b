#include "kinect3d_modeling/model_evaluation.h"

#include <random>

#include <gtest/gtest.h>

#include "kinect3d_capture/builtin_objects.h"
#include "kinect3d_capture/error.h"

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
