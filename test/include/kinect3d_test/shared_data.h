#pragma once
// Locating ../shared/data for tests and benchmarks. Tests that need it skip with a clear message
// when it is absent (a user's clone); CI always has it.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace kinect3d_test {

/// The shared data folder: $KINECT3D_SHARED_DATA if set, else the path configured at build time.
inline std::string sharedDataDir() {
  if (const char* env = std::getenv("KINECT3D_SHARED_DATA")) return env;
#ifdef KINECT3D_SHARED_DATA
  return KINECT3D_SHARED_DATA;
#else
  return "../shared/data";
#endif
}

inline std::string sharedData(const std::string& relative) { return sharedDataDir() + "/" + relative; }

/// A fresh, empty scratch folder for one test.
inline std::string scratchDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("kinect3d_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace kinect3d_test

/// Skips the current test, naming the path, when a shared data file or folder is missing.
#define KINECT3D_REQUIRE_SHARED_DATA(relative)                                                        \
  do {                                                                                                \
    const std::string kinect3d_path_ = kinect3d_test::sharedData(relative);                          \
    if (!std::filesystem::exists(kinect3d_path_)) {                                                   \
      GTEST_SKIP() << "shared test data not found: " << kinect3d_path_                                \
                   << " (clone next to ../shared or set KINECT3D_SHARED_DATA)";                       \
    }                                                                                                 \
  } while (0)
