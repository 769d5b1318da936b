#pragma once
// Error of a model against a reference surface (thesis 3.4.2). The thesis samples R = min(R1, R2)
// points (eq. 3.6), aligns the two clouds (RANSAC + ICP) and reports the RMSE of corresponding points
// (eq. 3.7), averaged over five random samplings. With simulated scans the model and the reference share
// the `object` frame exactly, so the alignment step is skipped by default (`align` false): aligning would
// hide registration error. With `align` (kinect3d evaluate, a model and a laser scan in frames of their
// own) each trial aligns the model to the reference as the thesis does: RANSAC on FPFH features
// (fpfh_registration.h, PCL's SampleConsensusPrerejective) then the project's fine ICP (sift_icp.h,
// point-to-plane, without the SIFT term), each trial with its own seed; the RMSE is the mean of the trials.
// The correspondence of a model point is its nearest point of the reference surface, sampled densely
// (area-uniform) from the reference mesh so the sampling spacing does not inflate the error; a reference
// without triangles (a point cloud) is used as its points.
// Beside eq. 3.7 it reports the usual multi-view-stereo figures (Knapitsch et al., "Tanks and Temples",
// 2017): accuracy (median model -> reference distance), completeness (median reference -> model
// distance) and, at each threshold tau, precision, recall and their harmonic mean, the F-score.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {

struct ModelEvaluationParameters {
  /// Reference surface samples per square metre (1e7 = one per 0.1 mm^2; spacing ~0.3 mm).
  double reference_density = 1e7;
  int repetitions = 5;                   ///< Random samplings averaged (eq. 3.7 repeated, as the thesis does).
  double completeness_distance = 0.002;  ///< Reference counted as covered within this distance (m).
  unsigned seed = 1;
  /// Align the model to the reference first (RANSAC + ICP, one alignment per repetition).
  bool align = false;
  /// Voxel of the FPFH / RANSAC stage (m); 0 = the reference's bounding-box diagonal / 40.
  float align_voxel = 0.f;
  /// F-score thresholds tau (m).
  std::vector<double> fscore_thresholds = {0.001, 0.002};
  /// Threads of the nearest-neighbour queries (each query's distance has its own slot and the sums run in
  /// order afterwards, so the figures do not depend on the count).
  int threads = 2;
};

struct FScore {
  double threshold_mm = 0;
  double precision = 0;  ///< Model points within tau of the reference.
  double recall = 0;     ///< Reference samples within tau of the model.
  double fscore = 0;     ///< 2 P R / (P + R)
};

struct ModelEvaluation {
  size_t model_points = 0;
  size_t reference_points = 0;
  size_t sampled = 0;  ///< R of eq. 3.6
  double rmse_mm = 0;  ///< eq. 3.7, mean over the repetitions
  double mean_mm = 0;
  double median_mm = 0;
  double p95_mm = 0;
  /// Signed distance of the model's points along the reference's normal (positive outside; the model's
  /// points with the first trial's pose, each against its nearest reference sample's triangle plane): mean,
  /// median and RMS (mm). A model that sits inside the true surface reads negative. NaN for a reference
  /// without triangles.
  double signed_mean_mm = NAN;
  double signed_median_mm = NAN;
  double signed_rms_mm = NAN;
  double completeness = 0;            ///< Fraction of reference samples within completeness_distance of the model.
  double accuracy_mm = 0;             ///< Median model -> reference distance.
  double completeness_median_mm = 0;  ///< Median reference -> model distance.
  std::vector<FScore> fscores;        ///< One per ModelEvaluationParameters::fscore_thresholds.
  std::vector<double> trial_rmse_mm;  ///< eq. 3.7 of each repetition (rmse_mm is their mean).
  double rmse_std_mm = 0;             ///< Standard deviation of the trials.
  /// With `align`: whether every trial's RANSAC found a pose, and the model -> reference transform of the
  /// first trial (the one accuracy, completeness and F-scores are measured with).
  bool aligned = false;
  int aligned_trials = 0;
  Eigen::Matrix4d alignment = Eigen::Matrix4d::Identity();
  double alignment_fitness = 0;  ///< ICP fitness of the first trial.
  std::string status;
};

class ModelEvaluator {
 public:
  ModelEvaluator() = default;
  explicit ModelEvaluator(const ModelEvaluationParameters& parameters) : parameters_(parameters) {}
  /// `reference` as loaded by kinect3d::loadMesh (reference.ply), or vertices only (a point cloud). Throws
  /// InputError when the model or the reference is empty. With `align`, a trial whose RANSAC finds no pose
  /// keeps the identity and says so in `status`.
  void compute(const ViewCloud& model, const TriangleMesh& reference, ModelEvaluation& result) const;

 private:
  ModelEvaluationParameters parameters_;
};

/// Area-uniform random samples of the mesh surface, `density` per square metre (a triangle's expected
/// count rounded at random), followed by the mesh's own vertices.
std::vector<Eigen::Vector3f> sampleMeshSurface(const TriangleMesh& mesh, double density, unsigned seed);

/// Flatness of a model's planar faces (issue 12's "plane RMS" of a box scan). The faces are found on the
/// reference: planes found one after another by RANSAC (PCL SampleConsensusModelPlane) on area-uniform samples of
/// its surface, a plane kept while it holds at least min_face_fraction of the samples. A model point belongs to a
/// face when its nearest reference sample is an inlier of that face lying at least edge_margin from every sample
/// of any other face (the edges and corners, which MLS and the sensor round, are not flatness) and the point is
/// within band of the face's plane. Per face: the RMS distance of those points to the plane fitted to them
/// (least squares, PCA: the flatness a user measures on a real scan) and to the reference plane (flatness plus
/// offset).
struct PlaneFlatnessParameters {
  double reference_density = 5e5;   ///< Reference samples per square metre (spacing ~1.4 mm).
  double ransac_distance = 0.0005;  ///< Inlier distance of a reference sample to its face's plane (m).
  double min_face_fraction = 0.03;  ///< Smallest face kept, as a fraction of the reference's samples.
  int max_faces = 12;
  double edge_margin = 0.005;  ///< Model points this close (m) to another face's samples are left out.
  double band = 0.003;         ///< Model points farther than this from the face's plane are left out (m).
  size_t min_points = 50;      ///< A face with fewer model points is reported without RMS (NaN).
  unsigned seed = 1;
};

struct FaceFlatness {
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  ///< Reference plane n.x + d = 0, |n| = 1.
  double area_m2 = 0;                               ///< Reference area of the face (its samples / density).
  size_t model_points = 0;
  double rms_mm = NAN;               ///< To the plane fitted to the face's model points.
  double rms_to_reference_mm = NAN;  ///< To the reference plane.
};

struct PlaneFlatness {
  std::vector<FaceFlatness> faces;
  double rms_mm = NAN;               ///< Over every face's points together (each point once).
  double rms_to_reference_mm = NAN;  ///< Likewise, to the reference planes.
  size_t model_points = 0;
};

/// Throws InputError when the model or the reference is empty; a reference with no face gives no faces.
PlaneFlatness planeFlatness(const ViewCloud& model, const TriangleMesh& reference,
                            const PlaneFlatnessParameters& parameters = PlaneFlatnessParameters());

/// Mean distance of each vertex of `mesh` to its nearest other vertex (m): the "point spacing" the
/// self-test's target is relative to.
double meanPointSpacing(const TriangleMesh& mesh);

}  // namespace kinect3d
