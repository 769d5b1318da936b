#pragma once
// `kinect3d bench <stage>`: each stage's benchmark lives in its own src/cli/bench_<stage>_command.cpp
// and registers itself with KINECT3D_BENCH; the one `bench` command (an inline variable, so it is
// registered exactly once however many files include this) dispatches on the stage name. Below it, the
// small helpers the benchmarks share: comma lists, percentiles, CPU time, aligned tables.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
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

/// "a,b,,c" -> {"a", "b", "c"}: the benchmarks' list options (--views 15,30, --sensor kinect1,kinect2).
inline std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> items;
  std::stringstream ss(list);
  for (std::string s; std::getline(ss, s, ',');)
    if (!s.empty()) items.push_back(s);
  return items;
}

/// The q-quantile (0..1) of v, linear between order statistics; NaN for an empty v.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

/// CPU milliseconds of this process (all its threads): unlike wall time, unaffected by other jobs on
/// the shared machine.
inline double cpuMilliseconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

/// A benchmark's result table: rows of cells printed with every column as wide as its widest cell
/// (text left-aligned, numbers right-aligned).
class BenchTable {
 public:
  explicit BenchTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void add(std::vector<std::string> row) {
    row.resize(header_.size());
    rows_.push_back(std::move(row));
  }
  size_t size() const { return rows_.size(); }

  /// `value` with `decimals` decimals; "-" for NaN (no value: e.g. no view had a pose).
  static std::string number(double value, int decimals) {
    if (!std::isfinite(value)) return "-";
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
    return buf;
  }

  void print(std::FILE* out = stdout) const {
    auto numeric = [](const std::string& cell) {
      return !cell.empty() &&
             (std::isdigit(static_cast<unsigned char>(cell[0])) || cell == "-" ||
              (cell[0] == '-' && cell.size() > 1 && std::isdigit(static_cast<unsigned char>(cell[1]))));
    };
    std::vector<size_t> width(header_.size());
    std::vector<bool> right(header_.size(), false);  // a column of numbers, header included, aligns right
    for (size_t c = 0; c < header_.size(); ++c) {
      width[c] = header_[c].size();
      for (const auto& r : rows_) width[c] = std::max(width[c], r[c].size());
      right[c] = !rows_.empty() && numeric(rows_[0][c]);
    }
    auto line = [&](const std::vector<std::string>& r) {
      std::string text;
      for (size_t c = 0; c < r.size(); ++c) {
        const std::string pad(width[c] - r[c].size(), ' ');
        text += (c ? "  " : "") + (right[c] ? pad + r[c] : r[c] + pad);
      }
      while (!text.empty() && text.back() == ' ') text.pop_back();
      std::fprintf(out, "%s\n", text.c_str());
    };
    line(header_);
    for (const auto& r : rows_) line(r);
  }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace kinect3d::cli

/// Registers `kinect3d bench <name>`: KINECT3D_BENCH("denoise", "hole filling on Middlebury", runBenchDenoise);
#define KINECT3D_BENCH(name, summary, fn) \
  static ::kinect3d::cli::BenchRegistrar KINECT3D_COMMAND_CONCAT(kinect3d_bench_, __LINE__)(name, summary, fn)
