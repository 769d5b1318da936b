// rostest checker for simulated_bag.test: runs `kinect3d simulate --bag`, plays the bag with
// `rosbag play` and checks what arrives: topics, message types, encodings, frame ids, sizes, stamps
// and the static transforms.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

namespace {

struct Received {
  std::mutex mutex;
  std::vector<sensor_msgs::Image> rgb, depth;
  std::vector<sensor_msgs::CameraInfo> rgb_info, depth_info;
  std::vector<geometry_msgs::TransformStamped> tf_static;
  std::map<std::string, std::string> types;  ///< topic -> type announced by the publisher (rosbag play)
  std::map<std::string, std::string> latched;
};

/// Subscribes to `topic`, keeping each message in `list` and the connection's type and latching.
template <class M>
ros::Subscriber keep(ros::NodeHandle& nh, Received* got, const std::string& topic, std::vector<M>* list) {
  return nh.subscribe<M>(topic, 10,
                         boost::function<void(const ros::MessageEvent<M const>&)>(
                             [got, topic, list](const ros::MessageEvent<M const>& event) {
                               std::lock_guard<std::mutex> lock(got->mutex);
                               list->push_back(*event.getMessage());
                               const auto& header = event.getConnectionHeader();
                               got->types[topic] = header.count("type") ? header.at("type") : "";
                               got->latched[topic] = header.count("latching") ? header.at("latching") : "0";
                             }));
}

TEST(SimulatedBag, PlaysDriverTopicsWithTheirTypesAndTfStatic) {
  ros::NodeHandle nh, pnh("~");
  int views = 4;
  pnh.param("views", views, views);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("kinect3d_simulated_bag_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string bag = (dir / "scan.bag").string();
  const std::string simulate = std::string(KINECT3D_CLI) + " simulate --out " + (dir / "views").string() +
                               " --object mug --views " + std::to_string(views) + " --bag " + bag;
  ASSERT_EQ(std::system(simulate.c_str()), 0) << simulate;

  Received got;
  std::vector<tf2_msgs::TFMessage> tf_messages;
  ros::Subscriber s1 = keep(nh, &got, "/camera/rgb/image_raw", &got.rgb);
  ros::Subscriber s2 = keep(nh, &got, "/camera/depth_registered/image_raw", &got.depth);
  ros::Subscriber s3 = keep(nh, &got, "/camera/rgb/camera_info", &got.rgb_info);
  ros::Subscriber s4 = keep(nh, &got, "/camera/depth_registered/camera_info", &got.depth_info);
  ros::Subscriber s5 = keep(nh, &got, "/tf_static", &tf_messages);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // -d: wait after advertising so our subscribers connect before the first message; -r: no need to wait 1 s per view.
  const std::string play = "rosbag play -q -d 2 -r 4 " + bag;
  ASSERT_EQ(std::system(play.c_str()), 0) << play;
  ros::WallDuration(1.0).sleep();
  spinner.stop();

  std::lock_guard<std::mutex> lock(got.mutex);
  EXPECT_EQ(got.types["/camera/rgb/image_raw"], "sensor_msgs/Image");
  EXPECT_EQ(got.types["/camera/depth_registered/image_raw"], "sensor_msgs/Image");
  EXPECT_EQ(got.types["/camera/rgb/camera_info"], "sensor_msgs/CameraInfo");
  EXPECT_EQ(got.types["/camera/depth_registered/camera_info"], "sensor_msgs/CameraInfo");
  EXPECT_EQ(got.types["/tf_static"], "tf2_msgs/TFMessage");
  EXPECT_EQ(got.latched["/tf_static"], "1") << "/tf_static must be latched";
  for (const auto& m : tf_messages) got.tf_static.insert(got.tf_static.end(), m.transforms.begin(), m.transforms.end());

  ASSERT_EQ(got.rgb.size(), static_cast<size_t>(views));
  ASSERT_EQ(got.depth.size(), static_cast<size_t>(views));
  EXPECT_EQ(got.rgb_info.size(), static_cast<size_t>(views));
  EXPECT_EQ(got.depth_info.size(), static_cast<size_t>(views));
  for (int i = 0; i < views; ++i) {
    EXPECT_EQ(got.rgb[i].encoding, "rgb8");
    EXPECT_EQ(got.depth[i].encoding, "16UC1");
    EXPECT_EQ(got.rgb[i].width, 640u);
    EXPECT_EQ(got.depth[i].height, 480u);
    EXPECT_EQ(got.rgb[i].header.frame_id, "camera_rgb_optical_frame");
    EXPECT_EQ(got.depth[i].header.frame_id, "camera_rgb_optical_frame");
    EXPECT_EQ(got.rgb[i].header.stamp, got.depth[i].header.stamp);
    EXPECT_DOUBLE_EQ(got.rgb_info[i].K[0], 525.0);
    if (i > 0) {
      EXPECT_NEAR((got.rgb[i].header.stamp - got.rgb[i - 1].header.stamp).toSec(), 1.0, 1e-6);
    }
  }
  std::set<std::string> children;
  for (const auto& t : got.tf_static) {
    EXPECT_EQ(t.header.frame_id, "camera_link");
    children.insert(t.child_frame_id);
  }
  EXPECT_EQ(children, (std::set<std::string>{"camera_rgb_optical_frame", "camera_depth_optical_frame"}));
  std::filesystem::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "simulated_bag_checker");
  return RUN_ALL_TESTS();
}
