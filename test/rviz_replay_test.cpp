// Checker of rviz_replay.test: rviz with launch/config/kinect3d.rviz on a private Xvfb display
// (test/scripts/with_xvfb.sh) watches a simulated scan replayed through the node graph. Screenshots
// (ImageMagick's `import`) are taken before the first view, while views arrive and once the model is
// built; rviz must be alive at each, the final 3D panel must show the model where its points project
// through the config's orbit camera, and the early and final panels must differ. Skips with the
// reason when Xvfb cannot start.
#include <signal.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <ros/ros.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kinect3d/ModelStatus.h"
#include "kinect3d/RegisteredView.h"

namespace {

std::mutex mutex;
int registered_views = 0;
kinect3d::ModelStatus::ConstPtr model_status;

void onView(const kinect3d::RegisteredView::ConstPtr&) {
  std::lock_guard<std::mutex> lock(mutex);
  ++registered_views;
}
void onStatus(const kinect3d::ModelStatus::ConstPtr& status) {
  std::lock_guard<std::mutex> lock(mutex);
  model_status = status;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

bool exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

/// rviz runs: its pid (written by with_xvfb.sh) is alive and no exit status was recorded.
bool rvizAlive(const std::string& xdir, std::string& why) {
  if (exists(xdir + "/exit")) {
    why = "rviz exited with status " + readFile(xdir + "/exit") + " (see the rviz lines of the rostest log)";
    return false;
  }
  const std::string pid = readFile(xdir + "/pid");
  if (pid.empty() || kill(std::stoi(pid), 0) != 0) {
    why = "rviz (pid '" + pid + "') is not running";
    return false;
  }
  return true;
}

cv::Mat screenshot(const std::string& display, const std::string& path) {
  const std::string cmd = "import -display " + display + " -window root " + path + " 2>&1";
  if (std::system(cmd.c_str()) != 0) return cv::Mat();
  return cv::imread(path, cv::IMREAD_COLOR);
}

/// The orbit view of the config (Views/Current: Distance, Focal Point, Pitch, Yaw), rviz's
/// OrbitViewController: the eye at focal + d (cos yaw cos pitch, sin yaw cos pitch, sin pitch), looking
/// at the focal point with the fixed frame's z up, vertical field of view pi/4 (Ogre's default).
struct OrbitView {
  double distance = 0, yaw = 0, pitch = 0;
  Eigen::Vector3d focal = Eigen::Vector3d::Zero();
};

bool readOrbitView(const std::string& config, OrbitView& view) {
  const std::string text = readFile(config);
  const auto number = [&](const std::string& key, double& value) {
    std::smatch m;
    if (!std::regex_search(text, m, std::regex("\\n\\s*" + key + ":\\s*(-?[0-9.]+)"))) return false;
    value = std::stod(m[1]);
    return true;
  };
  std::smatch m;
  const std::regex focal("Focal Point:\\s*\\{X:\\s*(-?[0-9.]+),\\s*Y:\\s*(-?[0-9.]+),\\s*Z:\\s*(-?[0-9.]+)\\}");
  if (!std::regex_search(text, m, focal)) return false;
  view.focal = Eigen::Vector3d(std::stod(m[1]), std::stod(m[2]), std::stod(m[3]));
  return number("Distance", view.distance) && number("Pitch", view.pitch) && number("Yaw", view.yaw);
}

/// Pixels of a `panel`-sized image where the model's points project.
cv::Mat projectModel(const pcl::PointCloud<pcl::PointXYZ>& model, const OrbitView& v, const cv::Size& panel) {
  const Eigen::Vector3d eye =
      v.focal + v.distance * Eigen::Vector3d(std::cos(v.yaw) * std::cos(v.pitch), std::sin(v.yaw) * std::cos(v.pitch),
                                             std::sin(v.pitch));
  const Eigen::Vector3d forward = (v.focal - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  const double f = 0.5 * panel.height / std::tan(M_PI / 8.0);
  cv::Mat mask = cv::Mat::zeros(panel, CV_8U);
  for (const auto& p : model) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - eye;
    const double z = d.dot(forward);
    if (z <= 0.01) continue;
    const int u = static_cast<int>(std::lround(0.5 * panel.width + f * d.dot(right) / z));
    const int w = static_cast<int>(std::lround(0.5 * panel.height - f * d.dot(up) / z));
    if (u >= 0 && w >= 0 && u < panel.width && w < panel.height) mask.at<uint8_t>(w, u) = 255;
  }
  // The points are sparse on screen; the surface between them is the model too.
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  return mask;
}

}  // namespace

TEST(RvizReplay, RvizStaysUpAndShowsTheModel) {
  ros::NodeHandle nh, pnh("~");
  std::string xdir, config, output_dir;
  int views = 0;
  ASSERT_TRUE(pnh.getParam("xvfb_dir", xdir));
  ASSERT_TRUE(pnh.getParam("config", config));
  ASSERT_TRUE(pnh.getParam("output_dir", output_dir));
  ASSERT_TRUE(pnh.getParam("views", views));
  std::string keep;
  pnh.param<std::string>("keep_screenshots", keep, "");

  ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (!exists(xdir + "/display") && !exists(xdir + "/skip") && ros::WallTime::now() < deadline)
    ros::WallDuration(0.1).sleep();
  if (exists(xdir + "/skip")) GTEST_SKIP() << "no X display for rviz: " << readFile(xdir + "/skip");
  ASSERT_TRUE(exists(xdir + "/display")) << "with_xvfb.sh wrote neither " << xdir << "/display nor /skip in 30 s";
  const std::string display = readFile(xdir + "/display");
  OrbitView orbit;
  ASSERT_TRUE(readOrbitView(config, orbit)) << config << ": no Orbit view (Distance, Focal Point, Pitch, Yaw)";

  ros::Subscriber views_sub = nh.subscribe("registration/views", 100, onView);
  ros::Subscriber status_sub = nh.subscribe("model/status", 10, onStatus);

  // Before the first view: rviz has drawn its window (the 3D panel is the largest area of the
  // config's background colour).
  ros::WallDuration(8.0).sleep();
  std::string why;
  ASSERT_TRUE(rvizAlive(xdir, why)) << "before the bag played: " << why;
  const cv::Mat start = screenshot(display, xdir + "/start.png");
  ASSERT_FALSE(start.empty()) << "import -display " << display << " failed";
  cv::Mat background;
  cv::inRange(start, cv::Scalar(48, 48, 48), cv::Scalar(48, 48, 48), background);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(background, labels, stats, centroids, 4);
  int panel_label = 0;
  for (int i = 1; i < n; ++i)
    if (panel_label == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(panel_label, cv::CC_STAT_AREA))
      panel_label = i;
  ASSERT_GT(panel_label, 0) << "no 3D panel of background 48;48;48 in " << xdir << "/start.png";
  // The grid and tf axes cut the background into pieces: the panel is the bounding box of the largest one.
  const cv::Rect panel(stats.at<int>(panel_label, cv::CC_STAT_LEFT), stats.at<int>(panel_label, cv::CC_STAT_TOP),
                       stats.at<int>(panel_label, cv::CC_STAT_WIDTH), stats.at<int>(panel_label, cv::CC_STAT_HEIGHT));
  ASSERT_GT(panel.area(), start.rows * start.cols / 8) << "3D panel " << panel << " is too small";

  // While views arrive.
  cv::Mat early;
  deadline = ros::WallTime::now() + ros::WallDuration(240.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (registered_views >= 2) break;
    }
    ASSERT_TRUE(rvizAlive(xdir, why)) << "while waiting for views: " << why;
    ros::WallDuration(0.2).sleep();
  }
  ros::WallDuration(2.0).sleep();  // rviz draws at 30 Hz; the cloud has arrived
  ASSERT_TRUE(rvizAlive(xdir, why)) << "while views arrive: " << why;
  early = screenshot(display, xdir + "/early.png");
  ASSERT_FALSE(early.empty());

  // After the model is built.
  deadline = ros::WallTime::now() + ros::WallDuration(300.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (model_status && (model_status->stage == "done" || model_status->stage == "failed")) break;
    }
    ASSERT_TRUE(rvizAlive(xdir, why)) << "while the scan runs: " << why;
    ros::WallDuration(0.2).sleep();
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_TRUE(model_status && model_status->stage == "done")
        << "no model built: " << (model_status ? model_status->message : "nothing on model/status");
    EXPECT_EQ(registered_views, views);
  }
  ros::WallDuration(4.0).sleep();  // the mesh marker is drawn
  ASSERT_TRUE(rvizAlive(xdir, why)) << "after the model was built: " << why;
  const cv::Mat final_shot = screenshot(display, xdir + "/final.png");
  ASSERT_FALSE(final_shot.empty());
  if (!keep.empty()) std::system(("cp " + xdir + "/final.png " + keep).c_str());

  // Where the model projects, the final panel is not background; before the scan it was.
  pcl::PointCloud<pcl::PointXYZ> model;
  ASSERT_EQ(pcl::io::loadPLYFile(output_dir + "/model_cloud.ply", model), 0) << output_dir << "/model_cloud.ply";
  ASSERT_GT(model.size(), 1000u);
  const cv::Mat projected = projectModel(model, orbit, panel.size());
  const int model_pixels = cv::countNonZero(projected);
  ASSERT_GT(model_pixels, 500) << "the model projects to almost nothing in the orbit view of " << config;
  const auto notBackground = [&](const cv::Mat& shot) {
    cv::Mat bg, fg;
    cv::inRange(shot(panel), cv::Scalar(48, 48, 48), cv::Scalar(48, 48, 48), bg);
    cv::bitwise_not(bg, fg);
    return fg;
  };
  const cv::Mat final_fg = notBackground(final_shot), start_fg = notBackground(start);
  const double final_cover = cv::countNonZero(final_fg & projected) / static_cast<double>(model_pixels);
  const double start_cover = cv::countNonZero(start_fg & projected) / static_cast<double>(model_pixels);
  RecordProperty("model_pixels", model_pixels);
  RecordProperty("final_cover", std::to_string(final_cover));
  EXPECT_GT(final_cover, 0.6) << "of the " << model_pixels << " pixels where the model projects, only " << final_cover
                              << " are drawn in " << xdir << "/final.png (panel " << panel << ")";
  EXPECT_LT(start_cover, 0.3) << "before any view, " << start_cover << " of the model's pixels were drawn already";
  EXPECT_GT(final_cover, start_cover + 0.3);

  // The early and the final 3D panels differ (the model grew, then the mesh replaced the cloud).
  cv::Mat diff, changed;
  cv::absdiff(early(panel), final_shot(panel), diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  cv::threshold(diff, changed, 10, 255, cv::THRESH_BINARY);
  EXPECT_GT(cv::countNonZero(changed), model_pixels / 10) << "early.png and final.png show the same 3D panel";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "rviz_replay_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
