#pragma once
// Error of a model against a reference surface (thesis 3.4.2). The thesis samples R = min(R1, R2)
// points (eq. 3.6), aligns the two clouds (RANSAC + ICP) and reports the RMSE of corresponding points
// (eq. 3.7), averaged over five random samplings. With simulated scans the model and the reference share
// the `object` frame exactly, so the alignment step is skipped: aligning would hide registration error.
// The correspondence of a model point is its nearest point of the reference surface, sampled densely
// (area-uniform) from the reference mesh so the sampling spacing does not inflate the error.
#include <string>

#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct ModelEvaluationParameters {
  /// Reference surface samples per square metre (1e7 = one per 0.1 mm^2; spacing ~0.3 mm).
  double reference_density = 1e7;
  int repetitions = 5;  ///< Random samplings averaged (eq. 3.7 repeated, as the thesis does).
  double completeness_distance = 0.002;  ///< Reference counted as covered within this distance (m).
  unsigned seed = 1;
};

struct ModelEvaluation {
  size_t model_points = 0;
  size_t reference_points = 0;
  size_t sampled = 0;          ///< R of eq. 3.6
  double rmse_mm = 0;          ///< eq. 3.7, mean over the repetitions
  double mean_mm = 0;
  double median_mm = 0;
  double p95_mm = 0;
  double completeness = 0;     ///< Fraction of reference samples within completeness_distance of the model.
};

class ModelEvaluator {
 public:
  ModelEvaluator() = default;
  explicit ModelEvaluator(const ModelEvaluationParameters& parameters) : parameters_(parameters) {}
  /// `reference` as loaded by kinect3d::loadMesh (reference.ply). Throws InputError when the model or the
  /// reference is empty.
  void compute(const ViewCloud& model, const TriangleMesh& reference, ModelEvaluation& result) const;

 private:
  ModelEvaluationParameters parameters_;
};

}  // namespace kinect3d
