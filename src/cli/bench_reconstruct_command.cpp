// kinect3d bench reconstruct: the speed and memory of the whole method (issue 12: 45 views end to end in
// <= 8 s, 75 views in <= 15 s, peak RSS <= 1 GB) beside a KinectFusion-style baseline on the same frames, in
// the same run. For each view count a simulated turntable scan (`kinect3d simulate`, the shared bunny at
// 0.7 m, Kinect v1 by default) is written once into the work folder; then
//   ours      `kinect3d reconstruct SCAN --out ...` (this executable, a child process: its wall time from
//             start to exit, its peak RSS from wait4, per-stage milliseconds and the RMSE from its
//             report.json), with any options given after `--`;
//   kinfu     a child process that reads the same views, segments them with the same green-screen
//             segmenter ours uses, and runs Open3D RGB-D odometry + ScalableTSDF (open3d_kinfu_baseline.h);
//             wall time from start to exit (reading included, the model's evaluation not), peak RSS from wait4.
// The ratio is ours / kinfu wall time. Each method runs --repeat times and the median wall time is kept.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/bench.h"
#include "cli/json_file.h"
#include "kinect3d_capture/error.h"
#include "kinect3d_capture/green_screen_segmenter.h"
#include "kinect3d_capture/triangle_mesh.h"
#include "kinect3d_capture/views_folder.h"
#include "kinect3d_modeling/model_evaluation.h"
#ifdef KINECT3D_HAVE_OPEN3D
#include "cli/open3d_kinfu_baseline.h"
#endif

extern char** environ;

namespace fs = std::filesystem;

namespace kinect3d::cli {
namespace {

struct ChildRun {
  int status = -1;
  double wall_ms = 0;
  double cpu_ms = 0;  ///< user + system time of the child (its threads together), from wait4
  double peak_rss_mb = 0;
};

/// The 1-minute load average (the machine is shared: wall time follows it, CPU time much less).
double loadAverage() {
  double load[1] = {NAN};
  return getloadavg(load, 1) == 1 ? load[0] : NAN;
}

ChildRun waitChild(pid_t pid, std::chrono::steady_clock::time_point start) {
  ChildRun run;
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) < 0) throw InputError("bench reconstruct: wait4 failed");
  run.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.peak_rss_mb = usage.ru_maxrss / 1024.0;
  run.cpu_ms = 1000.0 * (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
               (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1000.0;
  return run;
}

/// Runs this executable with `args` (output to `log`), waits; wall time and the child's peak RSS.
ChildRun runSelf(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {"/proc/self/exe"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int error = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) throw InputError("bench reconstruct: cannot start " + all[1] + ": " + std::strerror(error));
  return waitChild(pid, start);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

#ifdef KINECT3D_HAVE_OPEN3D
/// The baseline in a forked child (this process has started no thread yet, so fork is safe): read the
/// views, segment them, odometry + TSDF; the child writes its figures to `result_path` and exits.
ChildRun runKinfu(const std::string& scan, const std::string& result_path) {
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw InputError("bench reconstruct: fork failed");
  if (pid == 0) {
    int code = 0;
    try {
      const auto t0 = std::chrono::steady_clock::now();
      std::unique_ptr<FrameSource> source = openFrameFolder(scan);
      const GreenScreenSegmenter segmenter;
      std::vector<RGBDFrame> frames;
      for (size_t i = 0; i < source->size(); ++i) {
        RGBDFrame frame = source->read(i);
        if (!frame.hasMask()) {
          RGBDFrame segmented;
          if (segmenter.compute(frame, segmented).ok()) frame = std::move(segmented);
        }
        frames.push_back(std::move(frame));
      }
      const double read_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const KinfuBaselineResult r = open3dKinfuBaseline(frames);
      const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      nlohmann::json out = {{"read_segment_ms", read_ms},
                            {"odometry_tsdf_ms", r.milliseconds},
                            {"total_ms", total_ms},
                            {"lost", r.lost},
                            {"triangles", r.triangles}};
      const auto* views = dynamic_cast<const ViewsFolder*>(source.get());
      if (views && !views->referencePath().empty() && r.vertices.size() >= 100) {
        ViewCloud cloud;
        for (const Eigen::Vector3f& v : r.vertices) {
          ViewPoint p;
          p.getVector3fMap() = v;
          cloud.push_back(p);
        }
        ModelEvaluation e;
        ModelEvaluator().compute(cloud, loadMesh(views->referencePath()), e);
        out["rmse_mm"] = e.rmse_mm;
      }
      writeJsonFile(result_path, out, "baseline result");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench reconstruct: baseline failed: %s\n", e.what());
      code = 1;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(code);
  }
  return waitChild(pid, start);
}
#endif

int runBenchReconstruct(int argc, char** argv) {
  std::string views_list = "45,75", mesh = "/work/shared/data/meshes/bun_zipper.ply", up = "y", sensor = "kinect1";
  std::string work = "/tmp/kinect3d_bench_reconstruct", json_path;
  double distance = 0.7, scale = 1.0;
  int seed = 3, repeat = 1;
  bool baseline = true;
  // Options after `--` go to `kinect3d reconstruct` as they are.
  std::vector<std::string> reconstruct_options;
  int own = argc;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--") {
      own = i;
      for (int k = i + 1; k < argc; ++k) reconstruct_options.push_back(argv[k]);
      break;
    }
  }
  po::options_description options("bench reconstruct options");
  options.add_options()("views", po::value(&views_list)->default_value(views_list), "view counts, comma-separated")(
      "mesh", po::value(&mesh)->default_value(mesh), "mesh the scans are simulated from")(
      "scale", po::value(&scale)->default_value(scale), "mesh units to metres")("up", po::value(&up)->default_value(up),
                                                                                "mesh axis pointing up")(
      "distance", po::value(&distance)->default_value(distance), "camera to object centre (m)")(
      "sensor", po::value(&sensor)->default_value(sensor), "kinect1 or kinect2 (simulator and reconstruct)")(
      "seed", po::value(&seed)->default_value(seed), "simulator noise seed")(
      "repeat", po::value(&repeat)->default_value(repeat), "runs of each method; the median wall time is kept")(
      "baseline", po::value(&baseline)->default_value(baseline), "also run the KinectFusion-style baseline")(
      "work", po::value(&work)->default_value(work), "folder for the scans (kept and reused) and the outputs")(
      "json", po::value(&json_path)->default_value(""), "write the results here");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parseOptions(own, argv, "bench reconstruct [options] [-- reconstruct options]", options, pos, &vm)) return 0;
  if (repeat < 1) throw InputError("--repeat must be >= 1");
  if (!fs::exists(mesh)) {
    std::fprintf(stderr, "bench reconstruct: %s not found (shared data absent); nothing measured\n", mesh.c_str());
    return 0;
  }
#ifndef KINECT3D_HAVE_OPEN3D
  if (baseline) {
    std::fprintf(stderr, "bench reconstruct: built without Open3D; the baseline is skipped\n");
    baseline = false;
  }
#endif
  fs::create_directories(work);
  std::string extra;
  for (const std::string& o : reconstruct_options) extra += " " + o;
  const double load_start = loadAverage();
  std::printf("bench reconstruct: %s at %.2f m, %s, views %s; machine: %ld cores, 1-min load %.2f%s%s\n", mesh.c_str(),
              distance, sensor.c_str(), views_list.c_str(), sysconf(_SC_NPROCESSORS_ONLN), load_start,
              extra.empty() ? "" : "; reconstruct options:", extra.c_str());

  nlohmann::json results = nlohmann::json::array();
  BenchTable table({"views", "method", "wall s", "ratio", "CPU s", "CPU ratio", "peak RSS MB", "RMSE mm",
                    "registration s", "alignment s", "model s", "target s"});
  for (const std::string& item : splitList(views_list)) {
    const int views = std::stoi(item);
    const double target_s = views <= 45 ? 8.0 : 15.0;
    const std::string scan = (fs::path(work) / ("scan_" + std::to_string(views))).string();
    if (!fs::exists(fs::path(scan) / "poses.txt")) {
      const ChildRun sim = runSelf({"simulate", "--out", scan, "--mesh", mesh, "--scale", std::to_string(scale), "--up",
                                    up, "--distance", std::to_string(distance), "--views", std::to_string(views),
                                    "--seed", std::to_string(seed), "--sensor", sensor},
                                   scan + ".simulate.log");
      if (sim.status != 0) throw InputError("bench reconstruct: simulate failed, see " + scan + ".simulate.log");
    }
    // Ours.
    const std::string out = (fs::path(work) / ("ours_" + std::to_string(views))).string();
    std::vector<double> walls, cpus;
    ChildRun ours;
    for (int r = 0; r < repeat; ++r) {
      std::vector<std::string> args = {"reconstruct", scan, "--out", out, "--sensor", sensor};
      args.insert(args.end(), reconstruct_options.begin(), reconstruct_options.end());
      ours = runSelf(args, out + ".log");
      if (ours.status != 0) throw InputError("bench reconstruct: reconstruct failed, see " + out + ".log");
      walls.push_back(ours.wall_ms);
      cpus.push_back(ours.cpu_ms);
    }
    const double ours_ms = median(walls), ours_cpu_ms = median(cpus);
    nlohmann::json report;
    std::ifstream(fs::path(out) / "report.json") >> report;
    const nlohmann::json& ms = report["milliseconds"];
    auto stage = [&](const char* name) { return ms.contains(name) ? ms[name].get<double>() : 0.0; };
    const double model_ms =
        stage("sampling") + stage("fusion") + stage("mls") + stage("meshing") + stage("color") + stage("mesh_check");
    const double rmse = report.contains("evaluation") ? report["evaluation"]["rmse_mm"].get<double>() : NAN;
    nlohmann::json row = {{"views", views},
                          {"ours",
                           {{"wall_ms", ours_ms},
                            {"wall_ms_runs", walls},
                            {"cpu_ms", ours_cpu_ms},
                            {"cpu_ms_runs", cpus},
                            {"peak_rss_mb", ours.peak_rss_mb},
                            {"milliseconds", ms},
                            {"rmse_mm", rmse},
                            {"triangles", report["model"]["triangles"]},
                            {"boundary_fraction", report["model"]["mesh_quality"]["boundary_fraction"]},
                            {"views_registered", report["views_registered"]}}},
                          {"target_s", target_s}};
    double kinfu_ms = NAN, kinfu_cpu_ms = NAN;
#ifdef KINECT3D_HAVE_OPEN3D
    if (baseline) {
      const std::string kinfu_json = (fs::path(work) / ("kinfu_" + std::to_string(views) + ".json")).string();
      std::vector<double> kwalls, kcpus;
      ChildRun kinfu;
      for (int r = 0; r < repeat; ++r) {
        kinfu = runKinfu(scan, kinfu_json);
        if (kinfu.status != 0) throw InputError("bench reconstruct: the baseline failed");
        kwalls.push_back(kinfu.wall_ms);
        kcpus.push_back(kinfu.cpu_ms);
      }
      nlohmann::json k;
      std::ifstream(kinfu_json) >> k;
      // The child's own end-to-end time (without the evaluation of its mesh, which ours' wall time includes
      // but is small) is the baseline's figure.
      kinfu_ms = median(kwalls);
      kinfu_cpu_ms = median(kcpus);
      row["kinfu"] = {{"wall_ms", kinfu_ms},
                      {"wall_ms_runs", kwalls},
                      {"cpu_ms", kinfu_cpu_ms},
                      {"cpu_ms_runs", kcpus},
                      {"peak_rss_mb", kinfu.peak_rss_mb},
                      {"read_segment_ms", k["read_segment_ms"]},
                      {"odometry_tsdf_ms", k["odometry_tsdf_ms"]},
                      {"lost", k["lost"]},
                      {"rmse_mm", k.contains("rmse_mm") ? k["rmse_mm"] : nlohmann::json()}};
      row["ratio"] = ours_ms / kinfu_ms;
      row["cpu_ratio"] = ours_cpu_ms / kinfu_cpu_ms;
      table.add({std::to_string(views), "kinfu", BenchTable::number(kinfu_ms / 1000, 2), "1.00",
                 BenchTable::number(kinfu_cpu_ms / 1000, 2), "1.00", BenchTable::number(kinfu.peak_rss_mb, 0),
                 BenchTable::number(k.contains("rmse_mm") ? k["rmse_mm"].get<double>() : NAN, 3), "-", "-", "-", "-"});
    }
#endif
    table.add({std::to_string(views), "ours", BenchTable::number(ours_ms / 1000, 2),
               BenchTable::number(ours_ms / kinfu_ms, 2), BenchTable::number(ours_cpu_ms / 1000, 2),
               BenchTable::number(ours_cpu_ms / kinfu_cpu_ms, 2), BenchTable::number(ours.peak_rss_mb, 0),
               BenchTable::number(rmse, 3), BenchTable::number(stage("registration") / 1000, 2),
               BenchTable::number(stage("alignment") / 1000, 2), BenchTable::number(model_ms / 1000, 2),
               BenchTable::number(target_s, 0)});
    results.push_back(row);
    std::printf("  %d views: ours %.2f s wall, %.2f s CPU (peak %.0f MB)%s\n", views, ours_ms / 1000,
                ours_cpu_ms / 1000, ours.peak_rss_mb,
                std::isfinite(kinfu_ms) ? (", kinfu " + BenchTable::number(kinfu_ms / 1000, 2) + " s").c_str() : "");
    std::fflush(stdout);
  }
  const double load_end = loadAverage();
  std::printf("\n");
  table.print();
  std::printf(
      "(wall time from start to exit of each child process, median of %d; CPU = its user + system time, median; "
      "ratio = ours / kinfu; model s = sampling + fusion + mls + meshing + color + mesh_check; 1-min load %.2f "
      "before, %.2f after, %ld cores)\n",
      repeat, load_start, load_end, sysconf(_SC_NPROCESSORS_ONLN));
  if (!json_path.empty()) {
    writeJsonFile(json_path,
                  {{"benchmark", "reconstruct"},
                   {"mesh", mesh},
                   {"distance_m", distance},
                   {"sensor", sensor},
                   {"cores", sysconf(_SC_NPROCESSORS_ONLN)},
                   {"load_before", load_start},
                   {"load_after", load_end},
                   {"reconstruct_options", reconstruct_options},
                   {"repeat", repeat},
                   {"results", results}},
                  "benchmark results");
    std::printf("wrote %s\n", json_path.c_str());
  }
  return 0;
}

}  // namespace

KINECT3D_BENCH("reconstruct", "end-to-end time and peak memory of reconstruct beside a KinectFusion-style run",
               runBenchReconstruct);

}  // namespace kinect3d::cli
