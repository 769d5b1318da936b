#pragma once
// `kinect3d bench <stage>`: each stage's benchmark lives in its own src/cli/bench_<stage>_command.cpp
// and registers itself with KINECT3D_BENCH; the one `bench` command (an inline variable, so it is
// registered exactly once however many files include this) dispatches on the stage name.
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "cli/command.h"

namespace kinect3d::cli {

inline std::vector<Command>& benchmarks() {
  static std::vector<Command> registry;
  return registry;
}

inline int runBench(int argc, char** argv) {
  auto list = benchmarks();
  std::sort(list.begin(), list.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  const std::string stage = argc >= 2 ? argv[1] : "";
  for (const Command& b : list)
    if (b.name == stage) return b.run(argc - 1, argv + 1);
  if (stage.empty() || stage == "--help" || stage == "-h") {
    std::cout << "usage: kinect3d bench <stage> [options]   (kinect3d bench <stage> --help)\n\nbenchmarks:\n";
    for (const Command& b : list)
      std::cout << "  " << b.name << std::string(12 - std::min<size_t>(11, b.name.size()), ' ') << b.summary << "\n";
    return stage.empty() ? 2 : 0;
  }
  std::cerr << "kinect3d bench: unknown benchmark '" << stage << "' (kinect3d bench --help lists them)\n";
  return 2;
}

inline CommandRegistrar bench_command_registrar("bench", "run a stage's benchmark: kinect3d bench <stage> --help",
                                                runBench);

struct BenchRegistrar {
  BenchRegistrar(const std::string& name, const std::string& summary, std::function<int(int, char**)> run) {
    benchmarks().push_back({name, summary, std::move(run)});
  }
};

}  // namespace kinect3d::cli

/// Registers `kinect3d bench <name>`: KINECT3D_BENCH("denoise", "hole filling on Middlebury", runBenchDenoise);
#define KINECT3D_BENCH(name, summary, fn) \
  static ::kinect3d::cli::BenchRegistrar KINECT3D_COMMAND_CONCAT(kinect3d_bench_, __LINE__)(name, summary, fn)
