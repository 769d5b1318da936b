#include "ros/bag_writer.h"

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>

#include "kinect3d_capture/error.h"
#include "ros/conversions.h"

namespace kinect3d {
namespace {

/// camera_link (x forward, y left, z up; REP 103) -> optical frame (z forward, x right, y down).
geometry_msgs::TransformStamped opticalTransform(const std::string& parent, const std::string& child, double y,
                                                 const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = 0.0;
  t.transform.translation.y = y;
  t.transform.translation.z = 0.0;
  // roll -pi/2, yaw -pi/2, as openni2_launch / rgbd_launch publish it.
  t.transform.rotation.x = -0.5;
  t.transform.rotation.y = 0.5;
  t.transform.rotation.z = -0.5;
  t.transform.rotation.w = 0.5;
  return t;
}

ros::Time toRosTime(double seconds, const std::string& what) {
  if (!(seconds > 0.0)) throw InputError(what + ": bag stamps must be > 0 s (got " + std::to_string(seconds) + ")");
  return ros::Time(seconds);
}

}  // namespace

DriverBagWriter::DriverBagWriter(const std::string& path, double first_stamp, const std::string& camera_ns)
    : path_(path), ns_(camera_ns) {
  if (!ros::Time::isValid()) ros::Time::init();
  try {
    bag_.open(path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot create bag (" + std::string(e.what()) + ")");
  }
  open_ = true;
  const ros::Time stamp = toRosTime(first_stamp, path);
  tf2_msgs::TFMessage tf;
  // openni2_launch: camera_rgb_frame at y = -0.045 m, camera_depth_frame at y = -0.02 m from camera_link.
  tf.transforms.push_back(opticalTransform(ns_ + "_link", ns_ + "_rgb_optical_frame", -0.045, stamp));
  tf.transforms.push_back(opticalTransform(ns_ + "_link", ns_ + "_depth_optical_frame", -0.02, stamp));
  auto header = boost::make_shared<ros::M_string>();
  // A connection header given to Bag::write replaces the default one, so it carries the type fields too.
  (*header)["type"] = ros::message_traits::datatype(tf);
  (*header)["md5sum"] = ros::message_traits::md5sum(tf);
  (*header)["message_definition"] = ros::message_traits::definition(tf);
  (*header)["callerid"] = "/kinect3d_simulate";
  (*header)["latching"] = "1";  // rosbag play re-publishes it latched, like a static_transform_publisher
  bag_.write("/tf_static", stamp, tf, header);
}

DriverBagWriter::~DriverBagWriter() {
  try {
    close();
  } catch (...) {
  }
}

void DriverBagWriter::write(const RGBDFrame& frame) {
  if (!open_) throw InputError(path_ + ": bag already closed");
  const ros::Time stamp = toRosTime(frame.stamp, path_ + " view " + std::to_string(frame.view_id));
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = ns_ + "_rgb_optical_frame";  // registered: depth shares the colour camera's frame
  header.seq = frame.view_id;
  const sensor_msgs::CameraInfo info = ros_conversions::toCameraInfo(frame.intrinsics, header);
  bag_.write("/" + ns_ + "/rgb/image_raw", stamp, *ros_conversions::imageFromColor(frame.rgb, header));
  bag_.write("/" + ns_ + "/rgb/camera_info", stamp, info);
  bag_.write("/" + ns_ + "/depth_registered/image_raw", stamp,
             *ros_conversions::imageFromDepth(frame.depth, header, sensor_msgs::image_encodings::TYPE_16UC1));
  bag_.write("/" + ns_ + "/depth_registered/camera_info", stamp, info);
  ++written_;
}

void DriverBagWriter::close() {
  if (!open_) return;
  bag_.close();
  open_ = false;
}

}  // namespace kinect3d
