#pragma once
// The pid of a running ROS node, for node-graph tests that stop or kill a stage (faults_test, views_kept_test).
#include <string>

#include <ros/master.h>
#include <ros/network.h>
#include <ros/this_node.h>
#include <xmlrpcpp/XmlRpcClient.h>

namespace kinect3d_test {

/// Asked over the node's XML-RPC API (master lookupNode, then getPid); 0 when it is not running.
inline int nodePid(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return 0;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return 0;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      pid_result.size() < 3 || static_cast<int>(pid_result[0]) != 1)
    return 0;
  return static_cast<int>(pid_result[2]);
}

}  // namespace kinect3d_test
