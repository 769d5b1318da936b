<?xml version="1.0"?>
<!-- The driver alone (src/nodes/driver_node.cpp): any RGB-D device on the openni2_launch topic names
     <camera>/rgb/image_raw, <camera>/depth_registered/image_raw (16UC1 mm) and their camera_info,
     plus the static tf of the camera frames. Included by live.launch and record.launch. -->
<launch>
  <arg name="backend" default="openni2" doc="openni2 (PrimeSense/Xtion, .oni files), freenect (Kinect v1), sim or dataset"/>
  <arg name="device" default="" doc="openni2: URI, Dummy or .oni path (empty = first device); freenect: index; sim/dataset: folder"/>
  <arg name="camera" default="camera" doc="topic namespace and tf frame prefix"/>
  <arg name="mode" default="" doc="WIDTHxHEIGHT@FPS; empty = 640x480@30 when offered"/>
  <arg name="realtime" default="true" doc="recordings at their own pace (false: as fast as possible)"/>
  <arg name="rate" default="30.0" doc="sim/dataset playback rate (Hz)"/>
  <arg name="rgb_camera_info" default="" doc="camera_info YAML of the colour camera (the registered frames)"/>
  <arg name="depth_camera_info" default="" doc="camera_info YAML of the depth camera (freenect registration)"/>
  <arg name="wait_for_subscribers" default="false" doc="hold the stream until the driver topics have subscribers"/>

  <node pkg="kinect3d" type="driver" name="driver" output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/driver.yaml"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="device" value="$(arg device)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="realtime" value="$(arg realtime)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="rgb_camera_info" value="$(arg rgb_camera_info)"/>
    <param name="depth_camera_info" value="$(arg depth_camera_info)"/>
    <param name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>
  </node>
</launch>
