// kinect3d experiment: the thesis' tables re-measured on simulated turntable scans of the shared meshes and
// the built-in thesis objects — Table 3-1 (the error measure's self-test), Tables 3-2 / 3-3 (model RMSE
// against the number of views, Kinect v1 / v2, ours beside a KinectFusion-style baseline on the same
// frames), Tables 5-1, 5-3, 5-4 (baseline A against denoising, super-resolution, both; % improvement),
// Table 5-2 (the denoisers inside the pipeline at 45 views) and a colour table (novel-view PSNR of the
// blended against the nearest-view vertex colours). Prints the tables, and writes JSON, Markdown and PNG
// plots of RMSE against views on request.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <pcl/conversions.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/command.h"
#include "cli/evaluate_self_test.h"
#include "cli/experiment_objects.h"
#include "cli/json_file.h"
#include "cli/pose_error.h"
#include "cli/progress.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/turntable_simulator.h"
#include "kinect3d_capture/zbuffer_renderer.h"
#include "kinect3d_modeling/model_builder.h"
#include "kinect3d_modeling/model_evaluation.h"
#include "kinect3d_modeling/reconstruction_pipeline.h"
#ifdef KINECT3D_HAVE_OPEN3D
#include "cli/open3d_kinfu_baseline.h"
#endif

namespace fs = std::filesystem;

namespace kinect3d::cli {
namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (std::stringstream list(text); std::getline(list, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// One configuration of the pipeline: the thesis' "A" (no denoising, no super-resolution) and its variants.
struct Config {
  std::string name;
  DenoiseMethod denoise = DenoiseMethod::kNone;
  int superres = 1;
};

struct Scan {
  std::vector<RGBDFrame> frames;  ///< with the simulator's object masks
  std::vector<Eigen::Isometry3d> truth;
  TriangleMesh reference;
};

Scan simulate(const ExperimentObject& object, DepthSensorType sensor, int views, double distance, uint64_t seed) {
  TurntableSimulatorParams sim;
  sim.views = views;
  sim.distance = distance;
  sim.sensor = sensor;
  sim.up_axis = object.up_axis;
  sim.seed = seed;
  const TurntableSimulator simulator(object.mesh, sim);
  Scan scan;
  scan.reference = simulator.referenceMesh();
  for (size_t i = 0; i < simulator.size(); ++i) {
    SimulatedView view = simulator.renderView(i);
    view.frame.mask = view.gt_mask;
    view.frame.view_id = static_cast<uint32_t>(i);
    scan.truth.push_back(view.pose);
    scan.frames.push_back(std::move(view.frame));
  }
  return scan;
}

struct Cell {
  double rmse_mm = NAN;
  double accuracy_mm = NAN, completeness_mm = NAN, f1 = NAN, f2 = NAN;
  int registered = 0, views = 0, lost = 0;
  size_t dropped_vertices = 0;  ///< the baseline's mesh clean-up: vertices of small floating fragments
  /// Camera pose error against the ground truth over the views in the model: rotation (deg), translation (mm).
  double rotation_median_deg = NAN, rotation_max_deg = NAN, translation_median_mm = NAN;
  double seconds = 0;
  bool failed = false;    ///< Did not converge (see `converged`); the RMSE, if any, is of what was built.
  bool diverged = false;  ///< Worst pose beyond Convergence::diverged_rotation_deg: no RMSE.
  std::string note;
};

/// What "converged" means in Tables 3-2 / 3-3 (and the README): every view is in the model (ours: registered,
/// recovered or placed by the turntable step; the baseline: odometry succeeded on every frame) and no camera
/// pose is off the ground truth by more than `max_rotation_deg`. A run that passes builds a model of the whole
/// object from poses good enough to compare fusion with fusion; one that does not is reported as "did not
/// converge" with its reason and, for reference, the RMSE of what it built.
struct Convergence {
  double max_rotation_deg = 2.0;
  /// A run whose worst pose is this far off has diverged: its mesh is not a model of the object, and its RMSE
  /// is not computed (the thesis' "Failed"; nearest-neighbour queries from far-off points cost as much as a
  /// linear scan each, minutes per model).
  double diverged_rotation_deg = 20.0;
};

/// Median and worst rotation error and median translation error of `estimated` (view -> object) against
/// `truth` over the views in `use`, into `cell`; then `cell.failed` and `cell.note` by `convergence`.
void judgePoses(const std::vector<Eigen::Matrix4d>& estimated, const std::vector<Eigen::Isometry3d>& truth,
                const std::vector<bool>& use, const Convergence& convergence, Cell& cell) {
  std::vector<double> rot, trans;
  for (size_t i = 0; i < estimated.size() && i < truth.size(); ++i) {
    if (!use[i]) continue;
    const PoseError e = poseError(estimated[i], truth[i].matrix());  // at the camera centre
    rot.push_back(e.rotation_deg);
    trans.push_back(e.translation_mm);
  }
  auto median = [](std::vector<double> v) -> double {
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  cell.rotation_median_deg = median(rot);
  cell.translation_median_mm = median(trans);
  cell.rotation_max_deg = rot.empty() ? NAN : *std::max_element(rot.begin(), rot.end());
  if (std::isfinite(cell.rotation_max_deg) && cell.rotation_max_deg > convergence.max_rotation_deg) {
    cell.failed = true;
    char note[96];
    std::snprintf(note, sizeof note, "worst pose %.2f deg off (> %.1f)", cell.rotation_max_deg,
                  convergence.max_rotation_deg);
    cell.note += (cell.note.empty() ? "" : "; ") + std::string(note);
  }
  cell.diverged = std::isfinite(cell.rotation_max_deg) && cell.rotation_max_deg > convergence.diverged_rotation_deg;
  if (cell.diverged) cell.note += "; diverged, not evaluated";
}

nlohmann::json toJson(const Cell& c) {
  const auto num = jsonNumber;
  return {{"rmse_mm", num(c.rmse_mm)},
          {"accuracy_mm", num(c.accuracy_mm)},
          {"completeness_mm", num(c.completeness_mm)},
          {"fscore_1mm", num(c.f1)},
          {"fscore_2mm", num(c.f2)},
          {"registered", c.registered},
          {"views", c.views},
          {"lost", c.lost},
          {"dropped_vertices", c.dropped_vertices},
          {"rotation_median_deg", num(c.rotation_median_deg)},
          {"rotation_max_deg", num(c.rotation_max_deg)},
          {"translation_median_mm", num(c.translation_median_mm)},
          {"seconds", c.seconds},
          {"converged", !c.failed},
          {"diverged", c.diverged},
          {"failed", c.failed},
          {"note", c.note}};
}

void evaluateInto(const ViewCloud& model, const TriangleMesh& reference, Cell& cell) {
  ModelEvaluation e;
  ModelEvaluator().compute(model, reference, e);
  cell.rmse_mm = e.rmse_mm;
  cell.accuracy_mm = e.accuracy_mm;
  cell.completeness_mm = e.completeness_median_mm;
  if (e.fscores.size() >= 2) cell.f1 = e.fscores[0].fscore, cell.f2 = e.fscores[1].fscore;
}

/// Ground truth of a scan for judging a run: the reference surface and the poses (view -> object) of `frames`.
struct Truth {
  const TriangleMesh* reference = nullptr;
  const std::vector<Eigen::Isometry3d>* poses = nullptr;
  Convergence convergence;
  /// Also fuse the same registered views at the ground-truth poses into `true_pose_cell` (fusion error alone).
  Cell* true_pose_cell = nullptr;
};

/// The whole method (what `kinect3d reconstruct` runs) over `frames`; the model in `model`.
Cell runOurs(const std::vector<const RGBDFrame*>& frames, const Config& config, DepthSensorType sensor,
             ModelBuilderParameters builder, const Truth& truth, BuiltModel* model_out = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  ReconstructionPipelineParameters params;
  // The sensor's noise model for registration and fusion, as `reconstruct --sensor` sets it.
  params.registration.sift.noise = DepthNoiseModel::fromName(toString(sensor));
  builder.sampling.noise = params.registration.sift.noise;
  params.denoiser.method = config.denoise;
  params.superres.factor = config.superres;
  // Fused as `reconstruct` fuses by default (--fusion-frames denoised): the views before super-resolution.
  params.kept_frame = KeptFrame::kDenoised;
  ReconstructionPipeline pipeline(params);
  size_t next = 0;  // the next view is prepared on the second core while this one registers
  pipeline.addViews(
      [&](RGBDFrame& frame) {
        if (next >= frames.size()) return false;
        frame = *frames[next];
        frame.view_id = static_cast<uint32_t>(next++);
        return true;
      },
      [](const ViewOutcome&) {});
  GlobalAlignmentResult alignment;
  pipeline.align(alignment);
  // The views `reconstruct` fuses: registered, recovered by global alignment, or placed by the turntable step.
  std::vector<ModelViewInput> inputs, true_pose_inputs;
  std::vector<Eigen::Matrix4d> poses;
  std::vector<bool> in_model;
  for (size_t i = 0; i < pipeline.outcomes().size(); ++i) {
    const ViewOutcome& o = pipeline.outcomes()[i];
    poses.push_back(o.pose);
    in_model.push_back(o.inModel());
    if (!o.inModel()) continue;
    ModelViewInput in;
    in.cloud = o.registration.cloud;
    in.pose = o.pose;
    in.frame = o.frame;
    inputs.push_back(in);
    if (truth.true_pose_cell && truth.poses) {
      in.pose = (*truth.poses)[i].matrix();
      true_pose_inputs.push_back(in);
    }
  }
  Cell cell;
  cell.views = static_cast<int>(frames.size());
  cell.registered = static_cast<int>(inputs.size());
  if (inputs.empty()) {
    cell.failed = true;
    cell.note = "no view registered";
    return cell;
  }
  if (cell.registered < cell.views) {
    cell.failed = true;
    cell.note = std::to_string(cell.views - cell.registered) + " views not merged";
  }
  if (truth.poses) judgePoses(poses, *truth.poses, in_model, truth.convergence, cell);
  BuiltModel model;
  ModelBuilder(builder).compute(inputs, model);
  if (truth.reference && !cell.diverged) evaluateInto(*model.smoothed, *truth.reference, cell);
  cell.seconds = secondsSince(start);
  if (truth.true_pose_cell && truth.reference && !true_pose_inputs.empty()) {
    const auto fusion_start = std::chrono::steady_clock::now();
    Cell& t = *truth.true_pose_cell;
    t = Cell();
    t.views = cell.views;
    t.registered = cell.registered;
    BuiltModel at_truth;
    ModelBuilder(builder).compute(true_pose_inputs, at_truth);
    evaluateInto(*at_truth.smoothed, *truth.reference, t);
    t.rotation_median_deg = t.rotation_max_deg = t.translation_median_mm = 0;
    t.seconds = secondsSince(fusion_start);
  }
  if (model_out) *model_out = std::move(model);
  return cell;
}

#ifdef KINECT3D_HAVE_OPEN3D
/// The KinectFusion-style baseline on the scan's frames, which carry the same (ground-truth) masks ours gets;
/// with `at_truth`, its TSDF fusion alone at the ground-truth poses.
Cell runKinfu(const Scan& scan, const Convergence& convergence, bool at_truth = false) {
  std::vector<Eigen::Matrix4d> truth;
  for (const Eigen::Isometry3d& t : scan.truth) truth.push_back(t.matrix());
  const KinfuBaselineResult r = at_truth ? open3dTsdfFusion(scan.frames, truth) : open3dKinfuBaseline(scan.frames);
  Cell cell;
  cell.views = static_cast<int>(scan.frames.size());
  cell.registered = cell.views - r.lost;
  cell.lost = r.lost;
  cell.dropped_vertices = r.dropped_vertices;
  cell.seconds = r.milliseconds / 1000.0;
  // KinectFusion loses track between frames too far apart: the thesis reports such runs as "Failed".
  if (r.lost > 0) {
    cell.failed = true;
    cell.note = "tracking lost on " + std::to_string(r.lost) + " of " + std::to_string(cell.views - 1) + " frames";
  }
  judgePoses(r.poses, scan.truth, std::vector<bool>(r.poses.size(), true), convergence, cell);
  if (cell.diverged) return cell;
  if (r.vertices.size() < 100) {
    cell.failed = true;
    cell.note += (cell.note.empty() ? "" : "; ") + std::string("empty TSDF mesh");
    return cell;
  }
  ViewCloud cloud;
  for (const Eigen::Vector3f& v : r.vertices) {
    ViewPoint p;
    p.x = v.x(), p.y = v.y(), p.z = v.z();
    cloud.push_back(p);
  }
  evaluateInto(cloud, scan.reference, cell);
  return cell;
}
#endif

/// Novel-view colour error of a coloured mesh rendered into `frame` at `camera_from_object` over the frame's
/// object mask: PSNR (dB) over the mask pixels the model covers (colour accuracy; holes are a geometry
/// matter, the same for every colour mode) and the covered fraction of the mask.
struct NovelView {
  double psnr_db = NAN;
  double coverage = 0;
};

NovelView novelViewPsnr(const pcl::PolygonMesh& mesh, const RGBDFrame& frame,
                        const Eigen::Isometry3d& camera_from_object) {
  ViewCloud vertices;
  pcl::fromPCLPointCloud2(mesh.cloud, vertices);
  TriangleMesh m;
  for (const ViewPoint& p : vertices) {
    m.vertices.emplace_back(p.x, p.y, p.z);
    m.vertex_colors.emplace_back(p.r / 255.f, p.g / 255.f, p.b / 255.f);
  }
  for (const pcl::Vertices& f : mesh.polygons) {
    if (f.vertices.size() == 3) m.triangles.emplace_back(f.vertices[0], f.vertices[1], f.vertices[2]);
  }
  RenderOptions unshaded;
  unshaded.ambient = 1.f;
  unshaded.diffuse = 0.f;
  RenderedImage out;
  ZBufferRenderer(frame.intrinsics, unshaded).render({&m}, {camera_from_object.cast<float>()}, &out);
  if (const char* dump = std::getenv("KINECT3D_EXPERIMENT_DUMP")) {
    cv::Mat a, b;
    cv::cvtColor(out.rgb, a, cv::COLOR_RGB2BGR);
    cv::cvtColor(frame.rgb, b, cv::COLOR_RGB2BGR);
    cv::imwrite(std::string(dump) + "/render_" + std::to_string(frame.view_id) + ".png", a);
    cv::imwrite(std::string(dump) + "/truth_" + std::to_string(frame.view_id) + ".png", b);
  }
  double sum = 0;
  size_t n = 0, mask = 0;
  for (int v = 0; v < frame.height(); ++v) {
    for (int u = 0; u < frame.width(); ++u) {
      if (!frame.mask.at<uint8_t>(v, u)) continue;
      ++mask;
      if (!std::isfinite(out.depth.at<float>(v, u))) continue;
      const cv::Vec3b a = out.rgb.at<cv::Vec3b>(v, u), b = frame.rgb.at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) sum += (double(a[c]) - b[c]) * (double(a[c]) - b[c]);
      n += 3;
    }
  }
  NovelView r;
  r.coverage = mask ? static_cast<double>(n / 3) / mask : 0.0;
  if (n) r.psnr_db = 10.0 * std::log10(255.0 * 255.0 / std::max(1e-9, sum / n));
  return r;
}

struct Series {
  std::string label;
  cv::Scalar colour;
  std::vector<double> y;  ///< per x; NaN = no point
  bool dashed = false;
};

/// A line plot (RMSE against views) with OpenCV's drawing functions: axes, ticks, one polyline per series,
/// a legend.
void writePlot(const std::string& path, const std::string& title, const std::vector<int>& xs,
               const std::vector<Series>& series) {
  const int width = 720, height = 440, left = 70, right = 190, top = 40, bottom = 50;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double ymax = 0;
  for (const Series& s : series)
    for (double y : s.y)
      if (std::isfinite(y)) ymax = std::max(ymax, y);
  if (xs.empty()) return;
  // No point to draw (e.g. no run converged): the axes alone, so the plot still says so.
  ymax = ymax > 0 ? 1.1 * ymax : 1.0;
  const double xmin = xs.front(), xmax = std::max<double>(xs.back(), xs.front() + 1);
  auto px = [&](double x) { return left + (x - xmin) / (xmax - xmin) * (width - left - right); };
  auto py = [&](double y) { return height - bottom - y / ymax * (height - top - bottom); };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  cv::line(img, {left, height - bottom}, {width - right, height - bottom}, black, 1, cv::LINE_AA);
  cv::line(img, {left, height - bottom}, {left, top}, black, 1, cv::LINE_AA);
  for (int x : xs) {
    const int X = static_cast<int>(px(x));
    cv::line(img, {X, height - bottom}, {X, height - bottom + 5}, black);
    cv::putText(img, std::to_string(x), {X - 8, height - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  const double step = ymax > 4 ? 1.0 : ymax > 2 ? 0.5 : ymax > 0.8 ? 0.2 : 0.1;
  for (double y = 0; y <= ymax; y += step) {
    const int Y = static_cast<int>(py(y));
    cv::line(img, {left, Y}, {width - right, Y}, grey);
    char label[16];
    std::snprintf(label, sizeof label, "%.1f", y);
    cv::putText(img, label, {left - 38, Y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::putText(img, title, {left, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, "views", {(width - right + left) / 2 - 20, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, "RMSE mm", {6, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    for (size_t i = 0; i < xs.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const cv::Point p(static_cast<int>(px(xs[i])), static_cast<int>(py(s.y[i])));
      cv::circle(img, p, 3, s.colour, cv::FILLED, cv::LINE_AA);
      if (i + 1 < xs.size() && i + 1 < s.y.size() && std::isfinite(s.y[i + 1])) {
        const cv::Point q(static_cast<int>(px(xs[i + 1])), static_cast<int>(py(s.y[i + 1])));
        if (s.dashed) {
          for (double t = 0; t < 1.0; t += 0.1)
            cv::line(img, p + (q - p) * t, p + (q - p) * (t + 0.05), s.colour, 2, cv::LINE_AA);
        } else {
          cv::line(img, p, q, s.colour, 2, cv::LINE_AA);
        }
      }
    }
    const int ly = top + 16 + 20 * static_cast<int>(k);
    cv::line(img, {width - right + 12, ly - 4}, {width - right + 36, ly - 4}, s.colour, 2, cv::LINE_AA);
    cv::putText(img, s.label, {width - right + 42, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw InputError(path + ": cannot write the plot");
}

cv::Scalar palette(size_t i) {
  static const cv::Scalar colours[] = {{180, 90, 20},  {30, 120, 230}, {40, 160, 40},   {40, 40, 200},
                                       {160, 60, 160}, {20, 160, 180}, {110, 110, 110}, {0, 90, 160}};
  return colours[i % 8];
}

std::string fmt(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string cellText(const Cell& c) {
  return c.failed && !std::isfinite(c.rmse_mm) ? "n.c." : c.failed ? "n.c. (" + fmt(c.rmse_mm) + ")" : fmt(c.rmse_mm);
}

int runExperiment(int argc, char** argv) {
  std::string json_path, markdown_path, plots_dir, views_list = "15,30,45,60,75", objects_list = "all",
                                                   sensors = "kinect1,kinect2", tables_list = "3-1,3-2,5,5-2,color",
                                                   meshes = defaultSelfTestMeshes();
  double distance = 0.7;
  int color_views = 30, trials = 5;
  bool true_poses = false;
  Convergence convergence;
  uint64_t seed = 1;
  po::options_description options("experiment options");
  options.add_options()("json", po::value(&json_path), "write every cell here")("markdown", po::value(&markdown_path),
                                                                                "write the tables as Markdown here")(
      "plots", po::value(&plots_dir), "write PNG plots of RMSE against views into this folder")(
      "views", po::value(&views_list)->default_value(views_list), "views per 360 degree scan, comma-separated")(
      "objects", po::value(&objects_list)->default_value(objects_list),
      "objects: all, builtin, shared, or names (box, mug, cylinder, bunny, dragon, linemod01 ...)")(
      "meshes", po::value(&meshes)->default_value(meshes), "folder of the shared meshes")(
      "sensor", po::value(&sensors)->default_value(sensors), "kinect1,kinect2 (Tables 3-2 / 3-3; ch. 5 uses kinect1)")(
      "tables", po::value(&tables_list)->default_value(tables_list),
      "which tables: 3-1, 3-2 (3-2 and 3-3, per --sensor), 5 (5-1, 5-3, 5-4), 5-2, color")(
      "distance", po::value(&distance)->default_value(distance), "camera to turntable axis (m)")(
      "color-views", po::value(&color_views)->default_value(color_views),
      "colour table: views simulated; every other one reconstructs, the rest are rendered and compared")(
      "trials", po::value(&trials)->default_value(trials), "Table 3-1 trials")(
      "seed", po::value(&seed)->default_value(seed), "simulator noise seed")(
      "true-poses", po::bool_switch(&true_poses),
      "Tables 3-2 / 3-3: also fuse each method's frames at the ground-truth poses (its fusion error alone)")(
      "converged-deg", po::value(&convergence.max_rotation_deg)->default_value(convergence.max_rotation_deg),
      "Tables 3-2 / 3-3: a run converged when every view is in the model and no camera pose is off the truth by "
      "more than this (deg)")(
      "diverged-deg", po::value(&convergence.diverged_rotation_deg)->default_value(convergence.diverged_rotation_deg),
      "Tables 3-2 / 3-3: a run whose worst camera pose is further off than this (deg) diverged; its RMSE is not "
      "computed");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv,
                    "experiment [--json OUT] [--markdown OUT.md] [--plots DIR] [--views 15,30,45,60,75] "
                    "[--objects all|NAMES] [--sensor kinect1,kinect2] [--tables 3-1,3-2,5,5-2,color]",
                    options, pos, &vm)) {
    return 0;
  }
  std::vector<int> views;
  for (const std::string& v : split(views_list)) {
    const int n = std::stoi(v);
    if (n < 3) throw InputError("--views: each count must be >= 3 (got " + v + ")");
    views.push_back(n);
  }
  std::sort(views.begin(), views.end());
  const std::vector<std::string> tables = split(tables_list);
  auto wants = [&](const std::string& t) { return std::find(tables.begin(), tables.end(), t) != tables.end(); };
  const std::vector<ExperimentObject> objects = loadExperimentObjects(objects_list, meshes);
  if (objects.empty()) throw InputError("experiment: no object to scan (--objects " + objects_list + ")");
  std::vector<DepthSensorType> sensor_types;
  for (const std::string& s : split(sensors)) sensor_types.push_back(parseDepthSensorType(s));
  if (!plots_dir.empty()) fs::create_directories(plots_dir);

  const auto start = std::chrono::steady_clock::now();
  nlohmann::json out = {{"machine", "2 cores"}, {"distance_m", distance}, {"views", views}, {"seed", seed}};
  std::ostringstream md;
  md << "Simulated turntable scans at " << distance << " m (`kinect3d experiment --views " << views_list
     << " --objects " << objects_list << " --sensor " << sensors << "`). RMSE of eq. 3.7 in mm against the "
     << "reference surface, model and reference in the same `object` frame (no alignment: it would hide "
        "registration error).\n\n";

  // ---- Table 3-1 ------------------------------------------------------------------------------------------
  if (wants("3-1")) {
    const nlohmann::json t31 = runEvaluateSelfTest(meshes, trials, static_cast<unsigned>(seed), objects_list);
    out["table_3_1"] = t31;
    md << "**Table 3-1** (`kinect3d evaluate --self-test`): a point cloud against a random 80 % subset of itself "
          "moved 30° / 3 cm, aligned back by RANSAC + ICP, mean of "
       << trials
       << " trials.\n\n| object | points | spacing mm | RMSE mm, subset vs cloud | / spacing | RMSE mm, "
          "subset vs subset (thesis protocol) |\n|---|---|---|---|---|---|\n";
    for (const auto& r : t31["rows"]) {
      md << "| " << r["object"].get<std::string>() << " | " << r["points"].get<size_t>() << " | "
         << fmt(r["spacing_mm"].get<double>()) << " | " << fmt(r["rmse_subset_vs_cloud_mm"].get<double>(), "%.4f")
         << " | " << fmt(r["ratio_to_spacing"].get<double>(), "%.4f") << " | "
         << fmt(r["rmse_subset_vs_subset_mm"].get<double>(), "%.3f") << " |\n";
    }
    md << "\n";
  }

  // ---- the reconstruction grid ------------------------------------------------------------------------------
  const Config A{"A", DenoiseMethod::kNone, 1};
  std::vector<Config> ch5 = {{"denoise", DenoiseMethod::kTrilateral, 1},
                             {"superres", DenoiseMethod::kNone, 2},
                             {"both", DenoiseMethod::kTrilateral, 2}};
  std::vector<Config> denoisers = {{"B_Guide", DenoiseMethod::kGuided, 1},
                                   {"B_JBF", DenoiseMethod::kJointBilateral, 1},
                                   {"B_ours", DenoiseMethod::kTrilateral, 1}};
  const int table52_views =
      *std::min_element(views.begin(), views.end(), [](int a, int b) { return std::abs(a - 45) < std::abs(b - 45); });
  // cells[sensor][object][views][config]
  std::map<std::string, std::map<std::string, std::map<int, std::map<std::string, Cell>>>> cells;
  const bool grid = wants("3-2") || wants("5") || wants("5-2");
  size_t total = 0;
  for (DepthSensorType sensor : sensor_types) {
    for (size_t o = 0; o < objects.size(); ++o) {
      for (int n : views) {
        total += wants("3-2") ? (true_poses ? 3 : 2) : 0;
        if (sensor == DepthSensorType::kKinect1 && wants("5")) total += 3 + (wants("3-2") ? 0 : 1);
        if (sensor == DepthSensorType::kKinect1 && wants("5-2") && n == table52_views) total += 3;
      }
    }
  }
  ProgressBar progress(grid ? total : 0, "runs");
  size_t done = 0;
  auto run = [&](const std::string& sensor, const std::string& object, int n, const std::string& config,
                 const std::function<Cell()>& f) {
    Cell& slot = cells[sensor][object][n][config];
    if (std::isfinite(slot.rmse_mm) || slot.failed) return;
    progress.update(done, sensor + " " + object + " " + std::to_string(n) + " views: " + config);
    try {
      slot = f();
    } catch (const std::exception& e) {
      slot.failed = true;
      slot.note = e.what();
    }
    ++done;
    char line[256];
    std::snprintf(line, sizeof line, "  %-8s %-10s %3d views %-9s RMSE %s mm  (%d/%d merged, %.1f s)%s%s",
                  sensor.c_str(), object.c_str(), n, config.c_str(), fmt(slot.rmse_mm).c_str(), slot.registered,
                  slot.views, slot.seconds, slot.note.empty() ? "" : "  ", slot.note.c_str());
    progress.update(done, sensor + " " + object + " " + std::to_string(n) + " views: " + config, line, false);
  };
  if (grid) {
    for (DepthSensorType sensor_type : sensor_types) {
      const std::string sensor = toString(sensor_type);
      for (const ExperimentObject& object : objects) {
        for (int n : views) {
          const bool need_a = wants("3-2") || (sensor_type == DepthSensorType::kKinect1 &&
                                               (wants("5") || (wants("5-2") && n == table52_views)));
          const bool need_ch5 = sensor_type == DepthSensorType::kKinect1 && wants("5");
          const bool need_52 = sensor_type == DepthSensorType::kKinect1 && wants("5-2") && n == table52_views;
          if (!need_a && !need_ch5 && !need_52) continue;
          const Scan scan = simulate(object, sensor_type, n, distance, seed);
          std::vector<const RGBDFrame*> frames;
          for (const RGBDFrame& f : scan.frames) frames.push_back(&f);
          const ModelBuilderParameters builder;
          Truth truth{&scan.reference, &scan.truth, convergence, nullptr};
          if (need_a) {
            Cell at_truth;
            Truth a_truth = truth;
            if (true_poses && wants("3-2")) a_truth.true_pose_cell = &at_truth;
            run(sensor, object.name, n, "A", [&] { return runOurs(frames, A, sensor_type, builder, a_truth); });
            if (a_truth.true_pose_cell && std::isfinite(at_truth.rmse_mm))
              cells[sensor][object.name][n]["A_truth"] = at_truth;
          }
          if (wants("3-2")) {
#ifdef KINECT3D_HAVE_OPEN3D
            run(sensor, object.name, n, "KinFu", [&] { return runKinfu(scan, convergence); });
            if (true_poses)
              run(sensor, object.name, n, "KinFu_truth", [&] { return runKinfu(scan, convergence, true); });
#endif
          }
          if (need_ch5) {
            for (const Config& c : ch5)
              run(sensor, object.name, n, c.name, [&] { return runOurs(frames, c, sensor_type, builder, truth); });
          }
          if (need_52) {
            for (const Config& c : denoisers) {
              if (c.denoise == DenoiseMethod::kTrilateral && need_ch5) {
                cells[sensor][object.name][n][c.name] = cells[sensor][object.name][n]["denoise"];
                continue;
              }
              run(sensor, object.name, n, c.name, [&] { return runOurs(frames, c, sensor_type, builder, truth); });
            }
          }
        }
      }
    }
  }
  progress.finish();
  nlohmann::json grid_json;
  for (const auto& [sensor, by_object] : cells)
    for (const auto& [object, by_views] : by_object)
      for (const auto& [n, by_config] : by_views)
        for (const auto& [config, cell] : by_config)
          grid_json[sensor][object][std::to_string(n)][config] = toJson(cell);
  out["cells"] = grid_json;

  auto cell = [&](const std::string& sensor, const std::string& object, int n,
                  const std::string& config) -> const Cell* {
    const auto s = cells.find(sensor);
    if (s == cells.end()) return nullptr;
    const auto o = s->second.find(object);
    if (o == s->second.end()) return nullptr;
    const auto v = o->second.find(n);
    if (v == o->second.end()) return nullptr;
    const auto c = v->second.find(config);
    return c == v->second.end() ? nullptr : &c->second;
  };

  // ---- Tables 3-2 / 3-3 -------------------------------------------------------------------------------------
  if (wants("3-2")) {
    for (DepthSensorType sensor_type : sensor_types) {
      const std::string sensor = toString(sensor_type);
      const std::string name = sensor_type == DepthSensorType::kKinect2 ? "3-3" : "3-2";
      // One views x objects table of `value(KinFu cell, ours cell)`, KinFu and ours side by side.
      auto table = [&](const std::string& title, const std::string& kinfu_config, const std::string& ours_config,
                       const std::function<std::string(const Cell&)>& value) {
        std::printf("\n%s\n%6s", title.c_str(), "views");
        md << title << "\n\n| views |";
        for (const ExperimentObject& o : objects) {
          std::printf(" | %30s", o.name.c_str());
          md << " " << o.name << " KinFu | " << o.name << " ours |";
        }
        std::printf("\n");
        md << "\n|---|";
        for (size_t i = 0; i < objects.size(); ++i) md << "---|---|";
        md << "\n";
        for (auto it = views.rbegin(); it != views.rend(); ++it) {
          std::printf("%6d", *it);
          md << "| " << *it << " |";
          for (const ExperimentObject& o : objects) {
            const Cell* k = cell(sensor, o.name, *it, kinfu_config);
            const Cell* a = cell(sensor, o.name, *it, ours_config);
            const std::string kt = k ? value(*k) : "–", at = a ? value(*a) : "–";
            std::printf(" | %16s %13s", kt.c_str(), at.c_str());
            md << " " << kt << " | " << at << " |";
          }
          std::printf("\n");
          md << "\n";
        }
        md << "\n";
      };
      char convergence_text[160];
      std::snprintf(convergence_text, sizeof convergence_text,
                    "every view in the model and no camera pose more than %.1f° off the ground truth",
                    convergence.max_rotation_deg);
      table("**Table " + name + "** (" + sensor +
                "): RMSE (mm), KinFu = KinectFusion-style baseline (Open3D RGB-D odometry + TSDF), ours = the "
                "pipeline without denoising / super-resolution (the thesis' A), both on the same frames with the "
                "same (ground-truth) object masks. \"n.c. (x)\": did not converge (" +
                convergence_text + "), x = RMSE of what it built.",
            "KinFu", "A", cellText);
      table("**Table " + name + " poses** (" + sensor +
                "): camera rotation error against the ground truth, median / worst over the views (deg).",
            "KinFu", "A",
            [](const Cell& c) { return fmt(c.rotation_median_deg, "%.2f") + " / " + fmt(c.rotation_max_deg, "%.2f"); });
      if (true_poses) {
        table("**Table " + name + " at the true poses** (" + sensor +
                  "): RMSE (mm) of each method's fusion alone: the same frames (ours: the same registered views) "
                  "fused at the ground-truth poses.",
              "KinFu_truth", "A_truth", [](const Cell& c) { return fmt(c.rmse_mm); });
      }
      // The target: ours better than the baseline in every cell where the baseline converges.
      int compared = 0, ours_better = 0, kinfu_failed = 0, ours_failed = 0;
      std::string losses;
      for (const ExperimentObject& o : objects) {
        for (int n : views) {
          const Cell* k = cell(sensor, o.name, n, "KinFu");
          const Cell* a = cell(sensor, o.name, n, "A");
          if (!k || !a) continue;
          kinfu_failed += k->failed ? 1 : 0;
          ours_failed += a->failed ? 1 : 0;
          if (k->failed) continue;
          ++compared;
          if (!a->failed && a->rmse_mm < k->rmse_mm) {
            ++ours_better;
          } else {
            losses += (losses.empty() ? "" : ", ") + o.name + " " + std::to_string(n);
          }
        }
      }
      const std::string line =
          sensor + ": ours converged and better than the baseline in " + std::to_string(ours_better) + " of the " +
          std::to_string(compared) + " cells where the baseline converges" +
          (losses.empty() ? "" : " (not: " + losses + ")") + "; the baseline did not converge in " +
          std::to_string(kinfu_failed) + " cells, ours in " + std::to_string(ours_failed) + ".";
      std::printf("%s\n", line.c_str());
      md << line << "\n\n";
      out["comparison"][sensor] = {{"cells_baseline_converged", compared},
                                   {"ours_better", ours_better},
                                   {"baseline_not_converged", kinfu_failed},
                                   {"ours_not_converged", ours_failed},
                                   {"convergence", convergence_text}};
      if (!plots_dir.empty()) {
        std::vector<Series> series;
        for (size_t i = 0; i < objects.size(); ++i) {
          Series ours{objects[i].name + " ours", palette(i), {}, false},
              kinfu{objects[i].name + " KinFu", palette(i), {}, true};
          for (int n : views) {
            const Cell* a = cell(sensor, objects[i].name, n, "A");
            const Cell* k = cell(sensor, objects[i].name, n, "KinFu");
            ours.y.push_back(a && !a->failed ? a->rmse_mm : NAN);
            kinfu.y.push_back(k && !k->failed ? k->rmse_mm : NAN);
          }
          series.push_back(ours);
          series.push_back(kinfu);
        }
        const std::string path = plots_dir + "/rmse_vs_views_" + sensor + ".png";
        writePlot(path, "Table " + name + ": model RMSE vs views (" + sensor + "), dashed = KinFu", views, series);
        std::printf("wrote %s\n", path.c_str());
      }
    }
  }

  // ---- Tables 5-1, 5-3, 5-4 ---------------------------------------------------------------------------------
  if (wants("5") &&
      std::find(sensor_types.begin(), sensor_types.end(), DepthSensorType::kKinect1) != sensor_types.end()) {
    const std::string sensor = "kinect1";
    nlohmann::json summary;
    const std::pair<const char*, const char*> names[] = {{"5-1", "denoise"}, {"5-3", "superres"}, {"5-4", "both"}};
    std::vector<Series> mean_series = {{"A", palette(0), {}, false}};
    for (const auto& [table, config] : names) {
      std::printf("\nTable %s: A against %s (kinect1), RMSE mm and %% improvement\n", table, config);
      md << "**Table " << table << "** (kinect1): A against B = " << config
         << " (trilateral denoising, x2 edge-aware super-resolution, or both), RMSE mm and % improvement.\n\n| object "
            "| |";
      for (auto it = views.rbegin(); it != views.rend(); ++it) md << " " << *it << " |";
      md << "\n|---|---|";
      for (size_t i = 0; i < views.size(); ++i) md << "---|";
      md << "\n";
      double improvement_sum = 0;
      int improvement_n = 0;
      for (const ExperimentObject& o : objects) {
        std::string ra = "| " + o.name + " | A |", rb = "| | B |", ri = "| | % |";
        std::printf("  %-10s", o.name.c_str());
        for (auto it = views.rbegin(); it != views.rend(); ++it) {
          const Cell* a = cell(sensor, o.name, *it, "A");
          const Cell* b = cell(sensor, o.name, *it, config);
          const double va = a ? a->rmse_mm : NAN, vb = b ? b->rmse_mm : NAN;
          const double imp = 100.0 * (va - vb) / va;
          if (std::isfinite(imp)) improvement_sum += imp, ++improvement_n;
          ra += " " + fmt(va) + " |", rb += " " + fmt(vb) + " |", ri += " " + fmt(imp, "%.1f") + " |";
          std::printf("  %3d: %s -> %s (%s %%)", *it, fmt(va).c_str(), fmt(vb).c_str(), fmt(imp, "%+.1f").c_str());
        }
        std::printf("\n");
        md << ra << "\n" << rb << "\n" << ri << "\n";
      }
      const double mean = improvement_n ? improvement_sum / improvement_n : NAN;
      std::printf("  mean improvement: %s %%\n", fmt(mean, "%+.1f").c_str());
      md << "\nMean improvement: **" << fmt(mean, "%.1f") << " %** (thesis: "
         << (std::string(table) == "5-1"   ? "6.9"
             : std::string(table) == "5-3" ? "8.7"
                                           : "10.8")
         << " %).\n\n";
      summary[table] = {{"config", config}, {"mean_improvement_percent", jsonNumber(mean)}};
      mean_series.push_back({config, palette(mean_series.size()), {}, false});
    }
    out["chapter5"] = summary;
    if (!plots_dir.empty()) {
      for (int n : views) {
        for (Series& s : mean_series) {
          double sum = 0;
          int k = 0;
          for (const ExperimentObject& o : objects) {
            const Cell* c = cell(sensor, o.name, n, s.label);
            if (c && std::isfinite(c->rmse_mm)) sum += c->rmse_mm, ++k;
          }
          s.y.push_back(k ? sum / k : NAN);
        }
      }
      const std::string path = plots_dir + "/chapter5_rmse_vs_views.png";
      writePlot(path, "Tables 5-1/5-3/5-4: mean RMSE over objects (kinect1)", views, mean_series);
      std::printf("wrote %s\n", path.c_str());
    }
  }

  // ---- Table 5-2 --------------------------------------------------------------------------------------------
  if (wants("5-2") &&
      std::find(sensor_types.begin(), sensor_types.end(), DepthSensorType::kKinect1) != sensor_types.end()) {
    std::printf("\nTable 5-2: the denoisers inside the pipeline, %d views (kinect1), RMSE mm\n", table52_views);
    md << "**Table 5-2** (kinect1, " << table52_views
       << " views): the denoisers inside the pipeline, RMSE mm.\n\n| model |";
    for (const ExperimentObject& o : objects) md << " " << o.name << " |";
    md << "\n|---|";
    for (size_t i = 0; i < objects.size(); ++i) md << "---|";
    md << "\n";
    for (const std::string config : {"A", "B_Guide", "B_JBF", "B_ours"}) {
      std::printf("  %-8s", config.c_str());
      md << "| " << config << " |";
      for (const ExperimentObject& o : objects) {
        const Cell* c = cell("kinect1", o.name, table52_views, config);
        std::printf(" %10s", c ? fmt(c->rmse_mm).c_str() : "–");
        md << " " << (c ? fmt(c->rmse_mm) : "–") << " |";
      }
      std::printf("\n");
      md << "\n";
    }
    md << "\n";
  }

  // ---- colour: novel-view PSNR -------------------------------------------------------------------------------
  if (wants("color")) {
    std::printf(
        "\nColour: novel-view PSNR (dB) inside the object mask; %d views simulated (kinect1), the even ones "
        "reconstruct, the odd ones are rendered at their true poses\n",
        color_views);
    md << "**Colour** (kinect1, " << color_views << " views simulated: the " << color_views / 2
       << " even ones reconstruct, the model is rendered into the " << color_views / 2
       << " odd ones at their true poses): novel-view PSNR in dB inside the object mask, mean over the held-out "
          "views, over the mask pixels the model covers.\n\n| object | blend | nearest view | fused points | blend − "
          "nearest | mask "
          "covered % |\n|---|---|---|---|---|---|\n";
    nlohmann::json color_json = nlohmann::json::array();
    for (const ExperimentObject& object : objects) {
      const Scan scan = simulate(object, DepthSensorType::kKinect1, color_views, distance, seed);
      std::vector<const RGBDFrame*> train;
      for (size_t i = 0; i < scan.frames.size(); i += 2) train.push_back(&scan.frames[i]);
      std::map<std::string, double> psnr;
      double coverage = 0;
      for (const ColorBlendMode mode : {ColorBlendMode::kBlend, ColorBlendMode::kNearestView, ColorBlendMode::kFused}) {
        ModelBuilderParameters builder;
        builder.color.mode = mode;
        BuiltModel model;
        const Cell c = runOurs(train, A, DepthSensorType::kKinect1, builder, Truth{}, &model);
        double sum = 0, covered = 0;
        int k = 0;
        if (c.registered > 0) {
          for (size_t i = 1; i < scan.frames.size(); i += 2) {
            const NovelView p = novelViewPsnr(model.mesh, scan.frames[i], scan.truth[i].inverse());
            if (std::isfinite(p.psnr_db)) sum += p.psnr_db, covered += p.coverage, ++k;
          }
        }
        psnr[toString(mode)] = k ? sum / k : NAN;
        coverage = k ? covered / k : 0.0;
      }
      std::printf(
          "  %-10s blend %6.2f  nearest %6.2f  fused %6.2f  (blend - nearest %+.2f dB), %.1f %% of the mask "
          "covered\n",
          object.name.c_str(), psnr["blend"], psnr["nearest"], psnr["fused"], psnr["blend"] - psnr["nearest"],
          100.0 * coverage);
      md << "| " << object.name << " | " << fmt(psnr["blend"], "%.2f") << " | " << fmt(psnr["nearest"], "%.2f") << " | "
         << fmt(psnr["fused"], "%.2f") << " | " << fmt(psnr["blend"] - psnr["nearest"], "%+.2f") << " | "
         << fmt(100.0 * coverage, "%.1f") << " |\n";
      color_json.push_back({{"object", object.name},
                            {"psnr_blend_db", psnr["blend"]},
                            {"psnr_nearest_db", psnr["nearest"]},
                            {"psnr_fused_db", psnr["fused"]},
                            {"mask_coverage", coverage}});
    }
    md << "\n";
    out["color_psnr"] = color_json;
  }

  const double seconds = secondsSince(start);
  out["seconds"] = seconds;
  out["peak_rss_mb"] = peakRssMb();
  std::printf("\nexperiment: %.0f s, peak memory %.0f MB (2-core machine)\n", seconds, peakRssMb());
  md << "Run time " << fmt(seconds, "%.0f") << " s on the 2-core machine, peak memory " << fmt(peakRssMb(), "%.0f")
     << " MB.\n";
  if (!json_path.empty()) {
    writeJsonFile(json_path, out, "experiment results");
    std::printf("wrote %s\n", json_path.c_str());
  }
  if (!markdown_path.empty()) {
    std::ofstream f(markdown_path);
    f << md.str();
    if (!f) throw InputError(markdown_path + ": cannot write the Markdown tables");
    std::printf("wrote %s\n", markdown_path.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_COMMAND("experiment", "the thesis' tables (3-1, 3-2/3-3, 5-1 to 5-4, colour PSNR) on simulated scans",
                 runExperiment);

}  // namespace kinect3d::cli
