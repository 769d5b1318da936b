<?xml version="1.0"?>
<!-- The camera host of a two-host set-up (README, "Camera laptop + processing desktop"): the driver only,
     on a laptop the Kinect is plugged into; the stages run on another machine with processing.launch,
     both under one ROS master.
       laptop:  export ROS_MASTER_URI=http://desktop:11311 ROS_IP=<laptop's address>
                roslaunch kinect3d camera.launch backend:=freenect
       desktop: export ROS_MASTER_URI=http://desktop:11311 ROS_IP=<desktop's address>
                roslaunch kinect3d processing.launch mode:=manual rviz:=true
     A recorded scan is replayed from the camera host with rosbag play with its clock option instead, and
     processing.launch sim_time:=true. -->
<launch>
  <arg name="backend" default="freenect" doc="freenect (Microsoft Kinect v1), openni2 (PrimeSense, Xtion, Carmine, .oni), sim or dataset"/>
  <arg name="device" default="" doc="openni2: URI or .oni path (empty = first device); freenect: index; sim/dataset: folder"/>
  <arg name="camera" default="camera" doc="topic namespace of the driver"/>
  <arg name="device_mode" default="" doc="WIDTHxHEIGHT@FPS; empty = 640x480@30"/>
  <arg name="rate" default="30.0" doc="sim/dataset playback rate (Hz)"/>
  <arg name="rgb_camera_info" default="" doc="camera_info YAML of the colour camera"/>
  <arg name="depth_camera_info" default="" doc="camera_info YAML of the depth camera (freenect)"/>

  <include file="$(find kinect3d)/launch/includes/capture.launch.xml">
    <arg name="backend" value="$(arg backend)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="mode" value="$(arg device_mode)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rgb_camera_info" value="$(arg rgb_camera_info)"/>
    <arg name="depth_camera_info" value="$(arg depth_camera_info)"/>
  </include>
</launch>
