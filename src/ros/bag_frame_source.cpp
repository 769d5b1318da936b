#include "ros/bag_frame_source.h"

#include <cmath>
#include <filesystem>
#include <map>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "kinect3d_capture/error.h"
#include "ros/conversions.h"

namespace kinect3d {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Preferred first: registered depth in mm (openni2_launch, our driver), openni2_launch's metric and
// rectified registered depth, then TUM's metric depth.
const char* kDepthSuffixes[] = {"depth_registered/image_raw",
                                "depth_registered/image",
                                "depth_registered/hw_registered/image_rect",
                                "depth_registered/sw_registered/image_rect",
                                "depth/image",
                                "depth/image_raw"};
const char* kRgbSuffixes[] = {"rgb/image_raw", "rgb/image_color", "rgb/image_rect_color", "rgb/image"};

}  // namespace

bool isBagPath(const std::string& path) { return std::filesystem::path(path).extension() == ".bag"; }

BagFrameSource::BagFrameSource(const std::string& path, double max_difference, const CameraIntrinsics& fallback)
    : path_(path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": bag file not found");
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": cannot open bag (" + std::string(e.what()) + ")");
  }
  try {
    std::map<std::string, std::string> topics;  // name -> type
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) topics[c->topic] = c->datatype;
    auto find = [&topics](const char* const* suffixes, size_t n) {
      for (size_t i = 0; i < n; ++i) {
        for (const auto& [name, type] : topics) {
          if (type == "sensor_msgs/Image" && endsWith(name, suffixes[i])) return name;
        }
      }
      return std::string();
    };
    depth_topic_ = find(kDepthSuffixes, std::size(kDepthSuffixes));
    rgb_topic_ = find(kRgbSuffixes, std::size(kRgbSuffixes));
    if (depth_topic_.empty())
      throw InputError(path + ": no depth image topic (*/depth_registered/image_raw or */depth/image)");
    if (rgb_topic_.empty()) throw InputError(path + ": no colour image topic (*/rgb/image_raw or */rgb/image_color)");
    const std::string ns = depth_topic_.substr(0, depth_topic_.rfind('/'));
    std::string info_topic;
    for (const auto& [name, type] : topics) {
      if (type == "sensor_msgs/CameraInfo" && (name == ns + "/camera_info" || info_topic.empty())) info_topic = name;
    }

    std::vector<sensor_msgs::Image::ConstPtr> rgbs, depths;
    sensor_msgs::CameraInfo::ConstPtr info;
    rosbag::View view(bag, rosbag::TopicQuery({rgb_topic_, depth_topic_, info_topic}));
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTopic() == depth_topic_) {
        depths.push_back(m.instantiate<sensor_msgs::Image>());
      } else if (m.getTopic() == rgb_topic_) {
        rgbs.push_back(m.instantiate<sensor_msgs::Image>());
      } else if (!info) {
        info = m.instantiate<sensor_msgs::CameraInfo>();
      }
    }
    if (info && info->K[0] > 0) {
      intrinsics_ = ros_conversions::fromCameraInfo(*info);
    } else if (fallback.valid()) {
      intrinsics_ = fallback;
    } else {
      throw InputError(path + ": no camera_info on " + (info_topic.empty() ? ns + "/camera_info" : info_topic) +
                       " (record it, or pass intrinsics)");
    }
    for (const auto& d : depths) {
      if (!d) continue;
      sensor_msgs::Image::ConstPtr best;
      for (const auto& r : rgbs) {
        if (r && (!best || std::abs((r->header.stamp - d->header.stamp).toSec()) <
                               std::abs((best->header.stamp - d->header.stamp).toSec()))) {
          best = r;
        }
      }
      if (best && std::abs((best->header.stamp - d->header.stamp).toSec()) <= max_difference)
        pairs_.emplace_back(best, d);
    }
  } catch (const rosbag::BagException& e) {
    throw InputError(path + ": corrupt bag (" + std::string(e.what()) + ")");
  }
  if (pairs_.empty()) {
    throw InputError(path + ": no " + rgb_topic_ + " / " + depth_topic_ + " pairs within " +
                     std::to_string(max_difference) + " s");
  }
}

RGBDFrame BagFrameSource::read(size_t i) const {
  if (i >= pairs_.size()) throw InputError(path_ + ": frame index " + std::to_string(i) + " out of range");
  sensor_msgs::CameraInfo info = ros_conversions::toCameraInfo(intrinsics_, pairs_[i].second->header);
  RGBDFrame f = ros_conversions::frameFromImages(*pairs_[i].first, *pairs_[i].second, info);
  f.view_id = static_cast<uint32_t>(i);
  return f;
}

}  // namespace kinect3d
