// Ctrl-C on roslaunch during a scan writes what was built: runs test/scripts/launch_sigint.sh (the whole
// replay.launch on a master of its own, SIGINT to roslaunch once the modeling node holds 3 views).
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

TEST(LaunchSigint, CtrlCDuringAScanWritesWhatWasBuilt) {
  const std::string cmd = std::string("bash ") + KINECT3D_SOURCE_DIR + "/test/scripts/launch_sigint.sh 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_TRUE(pipe);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof(buf), pipe)) out += buf;
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 2) GTEST_SKIP() << out;
  EXPECT_EQ(code, 0) << out;
  std::printf("%s", out.c_str());
}
