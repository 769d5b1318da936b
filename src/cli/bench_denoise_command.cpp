// kinect3d bench denoise: the hole-filling benchmark of thesis 4.3.1 on the six Middlebury scenes,
// degraded Kinect-style (KinectDegradation), every method on the same degraded inputs, plus the
// time per 640x480 Kinect frame. Prints a table and writes JSON (--json).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>

#include "cli/bench.h"
#include "cli/denoise_options.h"
#include "cli/json_file.h"
#include "kinect3d_capture/depth_conversion.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/image_io.h"
#include "kinect3d_denoise/depth_denoiser.h"
#include "kinect3d_denoise/depth_metrics.h"
#include "kinect3d_denoise/kinect_degradation.h"

namespace kinect3d::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Row {
  std::string scene, method;
  double mae = NAN, mae_boundary = NAN, ssim = NAN, ms = NAN, cpu_ms = NAN;
  int holes = 0, boundary_holes = 0;
};

double threadCpuMilliseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct Timing {
  double wall_ms = NAN;  ///< wall-clock time
  double cpu_ms = NAN;   ///< CPU time of this thread: with --threads 1 all the work, and
                         ///< unaffected by other processes sharing the machine's cores
};

Timing timeOf(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  const double c0 = threadCpuMilliseconds();
  f();
  return {std::chrono::duration<double, std::milli>(Clock::now() - t0).count(), threadCpuMilliseconds() - c0};
}

int runBenchDenoise(int argc, char** argv) {
  po::options_description options("bench denoise options");
  std::string data, json, kinect, scenes_arg, dump;
  uint64_t seed = 1;
  int threads = 1, repeat = 3;
  KinectDegradationParams deg;
  DepthDenoiserParams base;  // every method's settings (--method is ignored: all methods run)
  std::string unused_method;
  options.add_options()("data", po::value(&data)->required(), "folder with <scene>_gt.png and <scene>_color.png")(
      "scenes", po::value(&scenes_arg)->default_value("art,book,dolls,laundry,moebius,reindeer"), "comma-separated")(
      "seed", po::value(&seed)->default_value(1), "degradation seed")("json", po::value(&json),
                                                                      "write the results as JSON here")(
      "dump", po::value(&dump), "write each scene's degraded input, edges E, J' and every method's output here")(
      "kinect", po::value(&kinect)->default_value(""),
      "a real 640x480 Kinect frame to time, as PREFIX (PREFIX_rgb.tiff + PREFIX_depth.tiff, 16-bit mm) "
      "(default: the first pcl_grabber frame next to --data)")("threads", po::value(&threads)->default_value(1),
                                                               "OpenCV threads (1 = one core, the target's setting)")(
      "repeat", po::value(&repeat)->default_value(10), "timing repetitions on the Kinect frame (fastest counts)")(
      "noise-sigma", po::value(&deg.noise_sigma)->default_value(deg.noise_sigma),
      "degradation: Gaussian noise (grey levels)")(
      "shadow-px-per-unit", po::value(&deg.shadow_px_per_unit)->default_value(deg.shadow_px_per_unit),
      "degradation: shadow width per grey level of disparity jump")(
      "max-shadow-px", po::value(&deg.max_shadow_px)->default_value(deg.max_shadow_px), "degradation: widest shadow")(
      "random-hole-fraction", po::value(&deg.random_hole_fraction)->default_value(deg.random_hole_fraction),
      "degradation: isolated holes in flat areas")(
      "blobs-per-megapixel", po::value(&deg.blobs_per_megapixel)->default_value(deg.blobs_per_megapixel),
      "degradation: hole blobs in flat areas")("edge-band-dropout",
                                               po::value(&deg.edge_band_dropout)->default_value(deg.edge_band_dropout),
                                               "degradation: drop-out probability at discontinuities");
  po::options_description method_options("method parameters (as for kinect3d denoise and the denoise node)");
  addDenoiseOptions(method_options, base, unused_method);
  options.add(method_options);
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(argc, argv, "bench denoise --data DIR [--seed S] [--json OUT]", options, pos, &vm)) return 0;
  deg.seed = seed;
  cv::setNumThreads(threads);

  std::vector<std::string> scenes;
  {
    std::stringstream ss(scenes_arg);
    for (std::string s; std::getline(ss, s, ',');)
      if (!s.empty()) scenes.push_back(s);
  }
  const std::vector<DenoiseMethod> methods = {DenoiseMethod::kTrilateral, DenoiseMethod::kJointBilateral,
                                              DenoiseMethod::kGuided, DenoiseMethod::kBicubic, DenoiseMethod::kMedian};
  std::vector<Row> rows;
  std::printf("Hole filling on Kinect-style degraded Middlebury (seed %llu, %d thread(s)); MAE in grey levels\n",
              static_cast<unsigned long long>(seed), threads);
  std::printf("%-9s %-11s %8s %10s %7s %9s %9s\n", "scene", "method", "MAE", "MAE_ob", "SSIM", "ms", "cpu ms");
  for (const std::string& scene : scenes) {
    const std::string gt_path = data + "/" + scene + "_gt.png", color_path = data + "/" + scene + "_color.png";
    const cv::Mat truth = depthToMetres(readSingleChannelImage(gt_path), gt_path);  // grey levels as they are
    const cv::Mat rgb = readColorImage(color_path);
    if (rgb.size() != truth.size()) throw InputError(color_path + ": size differs from " + gt_path);
    cv::Mat degraded;
    KinectDegradation(deg).compute(truth, degraded);
    DepthDenoiserParams params = base;
    params.edges.depth_units = DepthUnits::kQuantisationSteps;
    // J' of Eq. 4.13, from the degraded input (4.2.3), the same mask for every method.
    DepthEdgeResult edge_result;
    {
      DepthEdgeParams ep = params.edges;
      ep.noisy_depth.canny = ep.color.canny;
      DepthEdgeExtractor(ep).compute(rgb, degraded, edge_result);
    }
    auto grey = [](const cv::Mat& depth) {
      cv::Mat out;
      depthToUint16(depth, 1.0).convertTo(out, CV_8U);
      return out;
    };
    if (!dump.empty()) {
      fs::create_directories(dump);
      writeImage(dump + "/" + scene + "_degraded.png", grey(degraded));
      writeImage(dump + "/" + scene + "_edges.png", edge_result.edges);
      writeImage(dump + "/" + scene + "_color_edges.png", edge_result.color_edges);
      writeImage(dump + "/" + scene + "_boundary_holes.png", edge_result.boundary_holes_dilated);
    }
    for (DenoiseMethod method : methods) {
      params.method = method;
      cv::Mat recovered;
      Row row;
      row.scene = scene;
      row.method = toString(method);
      const Timing t = timeOf([&] { DepthDenoiser(params).compute(rgb, degraded, cv::Mat(), recovered); });
      row.ms = t.wall_ms;
      row.cpu_ms = t.cpu_ms;
      row.mae = holeMeanAbsoluteError(recovered, truth, degraded, cv::Mat(), &row.holes);
      row.mae_boundary =
          holeMeanAbsoluteError(recovered, truth, degraded, edge_result.boundary_holes_dilated, &row.boundary_holes);
      row.ssim = structuralSimilarity(recovered, truth, 255.0);
      if (!dump.empty()) writeImage(dump + "/" + scene + "_" + row.method + ".png", grey(recovered));
      std::printf("%-9s %-11s %8.3f %10.3f %7.4f %9.1f %9.1f\n", scene.c_str(), row.method.c_str(), row.mae,
                  row.mae_boundary, row.ssim, row.ms, row.cpu_ms);
      std::fflush(stdout);
      rows.push_back(row);
    }
  }

  // Per scene: the trilateral method's improvement over the best baseline (as Tables 4-1, 4-2 state it).
  std::printf("\n%-9s %14s %14s %16s %16s\n", "scene", "best base MAE", "MAE gain %", "best base MAE_ob",
              "MAE_ob gain %");
  double gain_sum = 0, gain_ob_sum = 0, min_gain = INFINITY, min_gain_ob = INFINITY;
  std::map<std::string, std::pair<double, double>> gains;
  for (const std::string& scene : scenes) {
    double ours = NAN, ours_ob = NAN, best = INFINITY, best_ob = INFINITY;
    for (const Row& r : rows) {
      if (r.scene != scene) continue;
      if (r.method == "trilateral") {
        ours = r.mae;
        ours_ob = r.mae_boundary;
      } else {
        best = std::min(best, r.mae);
        best_ob = std::min(best_ob, r.mae_boundary);
      }
    }
    const double g = 100.0 * (best - ours) / best, g_ob = 100.0 * (best_ob - ours_ob) / best_ob;
    gains[scene] = {g, g_ob};
    gain_sum += g;
    gain_ob_sum += g_ob;
    min_gain = std::min(min_gain, g);
    min_gain_ob = std::min(min_gain_ob, g_ob);
    std::printf("%-9s %14.3f %14.1f %16.3f %16.1f\n", scene.c_str(), best, g, best_ob, g_ob);
  }
  const double n_scenes = std::max<size_t>(1, scenes.size());
  std::printf("%-9s %14s %14.1f %16s %16.1f   (min %.1f / %.1f; targets 14 / 35)\n", "mean", "", gain_sum / n_scenes,
              "", gain_ob_sum / n_scenes, min_gain, min_gain_ob);

  // Speed on a real 640x480 Kinect frame, every method in the same run.
  if (kinect.empty()) {
    const fs::path grabber = fs::path(data) / ".." / "kinect_frames" / "pcl_grabber";
    if (fs::is_directory(grabber)) {
      std::vector<std::string> prefixes;
      for (const auto& e : fs::directory_iterator(grabber)) {
        const std::string name = e.path().string();
        const std::string suffix = "_depth.tiff";
        if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
          prefixes.push_back(name.substr(0, name.size() - suffix.size()));
      }
      std::sort(prefixes.begin(), prefixes.end());
      if (!prefixes.empty()) kinect = prefixes.front();
    }
  }
  std::map<std::string, Timing> kinect_ms;
  if (!kinect.empty()) {
    // One denoiser per method for the whole run, as the node keeps one for its stream of frames:
    // the trilateral method's buffers are then allocated by the first frame only.
    std::map<DenoiseMethod, DepthDenoiser> denoisers;
    Timing first_frame;  // the trilateral method's first frame, which allocates its buffers
    for (DenoiseMethod method : methods) {
      DepthDenoiserParams params = base;
      params.method = method;
      denoisers[method].setParams(params);
    }
    const cv::Mat depth = depthToMetres(readSingleChannelImage(kinect + "_depth.tiff"), kinect + "_depth.tiff");
    const cv::Mat rgb = readColorImage(kinect + "_rgb.tiff");
    std::printf(
        "\nKinect frame %s (%dx%d, %.1f %% holes), ms per frame (fastest of %d, methods interleaved), %d thread(s):\n",
        fs::path(kinect).filename().c_str(), depth.cols, depth.rows, 100.0 * holeFraction(depth), repeat, threads);
    // Methods interleaved, fastest of --repeat runs each: on a shared machine the load changes
    // from second to second, and the minimum is the run least disturbed by it.
    for (int rep = 0; rep < std::max(1, repeat); ++rep) {
      for (DenoiseMethod method : methods) {
        cv::Mat out;
        const Timing t = timeOf([&] { denoisers[method].compute(rgb, depth, cv::Mat(), out); });
        auto it = kinect_ms.find(toString(method));
        if (it == kinect_ms.end()) {
          kinect_ms[toString(method)] = t;
          if (method == DenoiseMethod::kTrilateral) first_frame = t;
        } else {
          it->second.wall_ms = std::min(it->second.wall_ms, t.wall_ms);
          it->second.cpu_ms = std::min(it->second.cpu_ms, t.cpu_ms);
        }
      }
    }
    for (DenoiseMethod method : methods) {
      const Timing& t = kinect_ms[toString(method)];
      std::printf("  %-11s %8.1f ms wall %8.1f ms cpu\n", toString(method).c_str(), t.wall_ms, t.cpu_ms);
    }
    std::printf("  (trilateral's first frame, allocating its buffers: %.1f ms wall %.1f ms cpu)\n", first_frame.wall_ms,
                first_frame.cpu_ms);
    std::printf("  trilateral / guided: %.2f wall, %.2f cpu   (target: trilateral <= 33 ms)\n",
                kinect_ms["trilateral"].wall_ms / kinect_ms["guided"].wall_ms,
                kinect_ms["trilateral"].cpu_ms / kinect_ms["guided"].cpu_ms);
  }

  if (!json.empty()) {
    nlohmann::json doc;  // NaN (a method that did not run) is written as null
    doc["benchmark"] = "denoise";
    doc["seed"] = seed;
    doc["threads"] = threads;
    doc["degradation"] = {{"noise_sigma", deg.noise_sigma},
                          {"shadow_px_per_unit", deg.shadow_px_per_unit},
                          {"max_shadow_px", deg.max_shadow_px},
                          {"random_hole_fraction", deg.random_hole_fraction},
                          {"blobs_per_megapixel", deg.blobs_per_megapixel},
                          {"edge_band_dropout", deg.edge_band_dropout}};
    nlohmann::json results = nlohmann::json::array();
    for (const Row& r : rows)
      results.push_back({{"scene", r.scene},
                         {"method", r.method},
                         {"mae", r.mae},
                         {"mae_boundary", r.mae_boundary},
                         {"ssim", r.ssim},
                         {"ms", r.ms},
                         {"cpu_ms", r.cpu_ms},
                         {"hole_pixels", r.holes},
                         {"boundary_hole_pixels", r.boundary_holes}});
    doc["results"] = results;
    for (const auto& [scene, g] : gains)
      doc["gain_vs_best_baseline_percent"][scene] = {{"mae", g.first}, {"mae_boundary", g.second}};
    doc["kinect_frame"] = kinect;
    for (const auto& [m, t] : kinect_ms) doc["kinect_ms"][m] = {{"wall", t.wall_ms}, {"cpu", t.cpu_ms}};
    if (kinect_ms.count("guided") && kinect_ms.count("trilateral"))
      doc["kinect_trilateral_over_guided_cpu"] = kinect_ms["trilateral"].cpu_ms / kinect_ms["guided"].cpu_ms;
    writeJsonFile(json, doc, "benchmark JSON");
    std::printf("wrote %s\n", json.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("denoise", "hole filling: trilateral (ch. 4) vs baselines on degraded Middlebury, Kinect frame time",
               runBenchDenoise);

}  // namespace kinect3d::cli
