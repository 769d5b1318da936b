<?xml version="1.0"?>
<!-- Records a scan to a rosbag for replay.launch: the driver topics and /tf_static.
     roslaunch kinect3d record.launch backend:=freenect bag:=$HOME/scan.bag
     (Without ROS, `kinect3d record` with the device freenect writes a views folder.) -->
<launch>
  <arg name="bag" doc="rosbag to write"/>
  <arg name="backend" default="freenect" doc="freenect (Kinect v1), openni2 (PrimeSense, Xtion, .oni), sim or dataset"/>
  <arg name="device" default="" doc="openni2: URI or .oni path; freenect: index; sim/dataset: folder"/>
  <arg name="camera" default="camera" doc="topic namespace of the driver"/>
  <arg name="device_mode" default="" doc="WIDTHxHEIGHT@FPS; empty = 640x480@30"/>
  <arg name="rgb_camera_info" default="" doc="camera_info YAML of the colour camera"/>
  <arg name="depth_camera_info" default="" doc="camera_info YAML of the depth camera (freenect)"/>

  <include file="$(find kinect3d)/launch/includes/capture.launch.xml">
    <arg name="backend" value="$(arg backend)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="mode" value="$(arg device_mode)"/>
    <arg name="rgb_camera_info" value="$(arg rgb_camera_info)"/>
    <arg name="depth_camera_info" value="$(arg depth_camera_info)"/>
    <arg name="wait_for_subscribers" value="true"/>
  </include>

  <node pkg="rosbag" type="record" name="recorder" output="screen"
        args="-O $(arg bag) $(arg camera)/rgb/image_raw $(arg camera)/rgb/camera_info $(arg camera)/depth_registered/image_raw $(arg camera)/depth_registered/camera_info $(arg camera)/end_of_stream /tf_static"/>
</launch>
