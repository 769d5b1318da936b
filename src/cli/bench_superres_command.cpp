// kinect3d bench superres: depth super-resolution (thesis ch. 5) on the six Middlebury scenes with the
// noisy protocol of Yang et al. (TIP 2014): <scene>_x2_noisy.png / _x4_noisy.png (ground truth area-
// downsampled plus Gaussian noise) upsampled with <scene>_color.png as the guide, compared with
// <scene>_gt.png (MAE and RMSE in grey levels over the pixels with ground truth > 0), every method on
// the same inputs; then the time per 640x480 output on one core, with its ratio to bicubic measured in
// the same run. Prints a table and writes JSON (--json).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/bench.h"
#include "cli/json_file.h"
#include "cli/superres_options.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_denoise/depth_super_resolution.h"

namespace kinect3d::cli {
namespace {

using Clock = std::chrono::steady_clock;

double threadCpuMilliseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct Timing {
  double wall_ms = NAN;  ///< median wall-clock time
  double cpu_ms = NAN;   ///< median CPU time of this thread (with --threads 1 all the work, and
                         ///< unaffected by other processes sharing the machine's cores)
};

/// Median over `repeat` runs after one warm-up run (first-touch page faults of the buffers).
Timing timeOf(const std::function<void()>& f, int repeat) {
  f();
  std::vector<double> wall, cpu;
  for (int i = 0; i < std::max(1, repeat); ++i) {
    const auto t0 = Clock::now();
    const double c0 = threadCpuMilliseconds();
    f();
    cpu.push_back(threadCpuMilliseconds() - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

/// MAE and RMSE in grey levels over the pixels with truth > 0; a hole in the output counts as 0, as it
/// would in the 8-bit file.
void errors(const cv::Mat& out, const cv::Mat& truth, double* mae, double* rmse) {
  double sum = 0.0, sum_sq = 0.0;
  size_t n = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const float t = truth.at<float>(y, x);
      if (!(t > 0.f)) continue;
      const float o = out.at<float>(y, x);
      const double e = (std::isfinite(o) ? o : 0.0) - t;
      sum += std::abs(e);
      sum_sq += e * e;
      ++n;
    }
  *mae = n ? sum / n : NAN;
  *rmse = n ? std::sqrt(sum_sq / n) : NAN;
}

struct Row {
  std::string scene, method;
  int factor = 0;
  double mae = NAN, rmse = NAN, cpu_ms = NAN;
};

int runBenchSuperres(int argc, char** argv) {
  po::options_description options("bench superres options");
  std::string data, json, scenes_arg, factors_arg, methods_arg, speed_scene;
  int threads = 1, repeat = 5;
  DepthSuperResolutionParams base;
  options.add_options()("data", po::value(&data)->required(),
                        "folder with <scene>_gt.png, <scene>_color.png, <scene>_x2_noisy.png, <scene>_x4_noisy.png")(
      "scenes", po::value(&scenes_arg)->default_value("art,book,dolls,laundry,moebius,reindeer"), "comma-separated")(
      "factors", po::value(&factors_arg)->default_value("2,4"), "comma-separated: 2, 4")(
      "methods", po::value(&methods_arg)->default_value("edge,bicubic,jbu,guided"), "comma-separated")(
      "json", po::value(&json), "write the results as JSON here")(
      "threads", po::value(&threads)->default_value(1), "OpenCV threads (1 = one core, the target's setting)")(
      "repeat", po::value(&repeat)->default_value(5), "timing repetitions per method (median)")(
      "speed_scene", po::value(&speed_scene)->default_value("art"),
      "scene whose centre crop is timed as a 640x480 output");
  addSuperResolutionParamOptions(options, base, false);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv, "bench superres --data DIR [--json OUT]", options, pos, &vm)) return 0;
  cv::setNumThreads(threads);
  const std::vector<std::string> scenes = splitList(scenes_arg);
  std::vector<int> factors;
  for (const std::string& f : splitList(factors_arg)) factors.push_back(std::stoi(f));
  std::vector<SuperResolutionMethod> methods;
  for (const std::string& m : splitList(methods_arg)) methods.push_back(superResolutionMethodFromString(m));

  DepthEdgeParams edge_params;
  edge_params.depth_units = DepthUnits::kQuantisationSteps;  // 8-bit grey levels as they are
  std::vector<Row> rows;
  std::printf("Depth super-resolution on noisy Middlebury (%d thread(s)); MAE / RMSE in grey levels, GT > 0\n",
              threads);
  std::printf("%-9s %6s %-8s %8s %8s %10s\n", "scene", "factor", "method", "MAE", "RMSE", "cpu ms");
  for (const std::string& scene : scenes) {
    const std::string gt_path = data + "/" + scene + "_gt.png", color_path = data + "/" + scene + "_color.png";
    const cv::Mat truth = depthToMetres(readSingleChannelImage(gt_path), gt_path);
    const cv::Mat rgb = readColorImage(color_path);
    if (rgb.size() != truth.size()) throw InputError(color_path + ": size differs from " + gt_path);
    for (int f : factors) {
      const std::string lr_path = data + "/" + scene + "_x" + std::to_string(f) + "_noisy.png";
      const cv::Mat depth_lr = depthToMetres(readSingleChannelImage(lr_path), lr_path);
      if (depth_lr.cols * f != truth.cols || depth_lr.rows * f != truth.rows)
        throw InputError(lr_path + ": not 1/" + std::to_string(f) + " of " + gt_path);
      const cv::Mat edges = superResolutionEdges(rgb, depth_lr, edge_params);
      for (SuperResolutionMethod method : methods) {
        DepthSuperResolutionParams params = base;
        params.factor = f;
        params.method = method;
        cv::Mat out;
        const double c0 = threadCpuMilliseconds();
        DepthSuperResolution(params).compute(rgb, depth_lr, edges, out);
        Row row;
        row.scene = scene;
        row.method = toString(method);
        row.factor = f;
        row.cpu_ms = threadCpuMilliseconds() - c0;
        errors(out, truth, &row.mae, &row.rmse);
        std::printf("%-9s %6d %-8s %8.3f %8.3f %10.1f\n", scene.c_str(), f, row.method.c_str(), row.mae, row.rmse,
                    row.cpu_ms);
        std::fflush(stdout);
        rows.push_back(row);
      }
    }
  }

  // Means per factor and method, and each method's worst per-scene ratio to bicubic.
  nlohmann::json summary = nlohmann::json::object();
  std::printf("\n%-6s %-8s %9s %9s %22s\n", "factor", "method", "mean MAE", "mean RMSE", "min bicubic/MAE ratio");
  for (int f : factors) {
    for (SuperResolutionMethod method : methods) {
      const std::string name = toString(method);
      double mae_sum = 0, rmse_sum = 0, min_ratio = INFINITY;
      int n = 0;
      for (const Row& r : rows) {
        if (r.factor != f || r.method != name) continue;
        mae_sum += r.mae;
        rmse_sum += r.rmse;
        ++n;
        for (const Row& b : rows)
          if (b.factor == f && b.scene == r.scene && b.method == "bicubic")
            min_ratio = std::min(min_ratio, b.mae / r.mae);
      }
      if (!n) continue;
      std::printf("%-6d %-8s %9.3f %9.3f %22.2f\n", f, name.c_str(), mae_sum / n, rmse_sum / n, min_ratio);
      summary["x" + std::to_string(f)][name] = {
          {"mean_mae", mae_sum / n}, {"mean_rmse", rmse_sum / n}, {"min_ratio_to_bicubic", min_ratio}};
    }
  }
  std::printf("targets: edge mean MAE <= 0.80 (x2), <= 1.10 (x4), every scene >= 3x better than bicubic\n");

  // Speed: the centre crop of one scene that upsamples to 640x480, every method in the same run.
  nlohmann::json speed = nlohmann::json::object();
  {
    const std::string color_path = data + "/" + speed_scene + "_color.png";
    const cv::Mat rgb_full = readColorImage(color_path);
    const cv::Size out_size(640, 480);
    if (rgb_full.cols < out_size.width || rgb_full.rows < out_size.height)
      throw InputError(color_path + ": smaller than 640x480");
    std::printf(
        "\nTime per 640x480 output (%s centre crop, %d thread(s), median of %d): cpu ms, wall ms, ratio to "
        "bicubic (cpu)\n",
        speed_scene.c_str(), threads, repeat);
    std::printf("%-6s %-8s %9s %9s %9s\n", "factor", "method", "cpu ms", "wall ms", "x bicubic");
    for (int f : factors) {
      const std::string lr_path = data + "/" + speed_scene + "_x" + std::to_string(f) + "_noisy.png";
      const cv::Mat lr_full = depthToMetres(readSingleChannelImage(lr_path), lr_path);
      const cv::Size lr_size(out_size.width / f, out_size.height / f);
      const cv::Rect lr_roi((lr_full.cols - lr_size.width) / 2, (lr_full.rows - lr_size.height) / 2, lr_size.width,
                            lr_size.height);
      const cv::Mat depth_lr = lr_full(lr_roi).clone();
      const cv::Mat rgb = rgb_full(cv::Rect(lr_roi.x * f, lr_roi.y * f, out_size.width, out_size.height)).clone();
      const cv::Mat edges = superResolutionEdges(rgb, depth_lr, edge_params);
      std::map<std::string, Timing> t;
      for (SuperResolutionMethod method : methods) {
        DepthSuperResolutionParams params = base;
        params.factor = f;
        params.method = method;
        const DepthSuperResolution sr(params);
        cv::Mat out;
        t[toString(method)] = timeOf([&] { sr.compute(rgb, depth_lr, edges, out); }, repeat);
      }
      const double bicubic_cpu = t.count("bicubic") ? t["bicubic"].cpu_ms : NAN;
      for (SuperResolutionMethod method : methods) {
        const std::string name = toString(method);
        std::printf("%-6d %-8s %9.2f %9.2f %9.1f\n", f, name.c_str(), t[name].cpu_ms, t[name].wall_ms,
                    t[name].cpu_ms / bicubic_cpu);
        speed["x" + std::to_string(f)][name] = {{"cpu_ms", t[name].cpu_ms},
                                                {"wall_ms", t[name].wall_ms},
                                                {"ratio_to_bicubic", t[name].cpu_ms / bicubic_cpu}};
      }
    }
    std::printf("target: edge x2 to 640x480 <= 50 ms on one core\n");
  }

  if (!json.empty()) {
    nlohmann::json rows_json = nlohmann::json::array();
    for (const Row& r : rows)
      rows_json.push_back({{"scene", r.scene},
                           {"factor", r.factor},
                           {"method", r.method},
                           {"mae", r.mae},
                           {"rmse", r.rmse},
                           {"cpu_ms", r.cpu_ms}});
    nlohmann::json params_json = nlohmann::json::object();
    for (const SuperResolutionParamRef& ref : superResolutionParamTable(base))
      std::visit([&](auto* value) { params_json[ref.name] = *value; }, ref.value);
    const nlohmann::json report = {{"benchmark", "superres"}, {"data", data},      {"threads", threads},
                                   {"params", params_json},   {"rows", rows_json}, {"summary", summary},
                                   {"speed_640x480", speed}};
    writeJsonFile(json, report, "benchmark JSON");
    std::printf("wrote %s\n", json.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("superres", "depth super-resolution x2/x4 on noisy Middlebury, and time per 640x480 output",
               runBenchSuperres);

}  // namespace kinect3d::cli
