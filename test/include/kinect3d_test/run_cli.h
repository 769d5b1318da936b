#pragma once
// Running the built `kinect3d` executable from a test, as a user runs it (needs KINECT3D_CLI defined
// to its path by CMake: $<TARGET_FILE:kinect3d_cli>).
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace kinect3d_test {

struct CliResult {
  int status;          ///< exit code
  std::string output;  ///< stdout and stderr, interleaved
};

inline CliResult runCli(const std::string& args) {
  const std::string cmd = std::string(KINECT3D_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (pipe && fgets(buf, sizeof(buf), pipe)) out += buf;
  const int status = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace kinect3d_test
