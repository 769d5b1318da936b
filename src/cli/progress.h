#pragma once
// Progress of a long CLI run (reconstruct, experiment): on a terminal one bar redrawn in place
// ("[#######.........]  12/45 views  registering"), otherwise (a pipe, a log file, CI) plain lines that
// a log reader can follow; plus the process' peak memory for the reports.
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <string>

namespace kinect3d::cli {

/// Peak resident set size of this process so far, in MB (getrusage ru_maxrss, kilobytes on Linux).
inline double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

class ProgressBar {
 public:
  /// `total` steps of `unit` ("views"); the bar is drawn only when stdout is a terminal, unless forced.
  ProgressBar(size_t total, std::string unit, bool terminal = isatty(fileno(stdout)) != 0)
      : total_(total), unit_(std::move(unit)), terminal_(terminal) {}
  ~ProgressBar() { finish(); }
  bool terminal() const { return terminal_; }

  /// Step `done` of total reached; `what` is the step's one-line status. Off a terminal `line` (when not
  /// empty) is printed as it is, on a terminal the bar is redrawn and `line` is not printed unless `keep`.
  void update(size_t done, const std::string& what, const std::string& line = "", bool keep = false) {
    if (!terminal_) {
      if (!line.empty()) std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      return;
    }
    if (keep && !line.empty()) std::printf("\r\033[K%s\n", line.c_str());
    const int width = 30;
    const int filled = total_ ? static_cast<int>(width * std::min(done, total_) / total_) : width;
    std::printf("\r\033[K[%s%s] %3zu/%zu %s  %s", std::string(filled, '#').c_str(),
                std::string(width - filled, '.').c_str(), done, total_, unit_.c_str(), what.c_str());
    std::fflush(stdout);
    drawn_ = true;
  }

  /// Clears the bar (before the summary lines); idempotent.
  void finish() {
    if (terminal_ && drawn_) {
      std::printf("\r\033[K");
      std::fflush(stdout);
    }
    drawn_ = false;
  }

 private:
  size_t total_;
  std::string unit_;
  bool terminal_;
  bool drawn_ = false;
};

}  // namespace kinect3d::cli
