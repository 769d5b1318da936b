<?xml version="1.0"?>
<!-- Scans an object live: a Kinect-class camera through the whole pipeline (DESIGN.md section 2).
     roslaunch kinect3d live.launch backend:=freenect            (Microsoft Kinect v1)
     roslaunch kinect3d live.launch backend:=openni2 mode:=manual (Xtion / Carmine; space takes a view)
     A simulated scan streams as if live with backend:=sim device:=<kinect3d simulate folder>. -->
<launch>
  <arg name="backend" default="freenect" doc="freenect (Microsoft Kinect v1), openni2 (PrimeSense, Xtion, Carmine, .oni), sim or dataset"/>
  <arg name="device" default="" doc="openni2: URI or .oni path (empty = first device); freenect: index; sim/dataset: folder"/>
  <arg name="camera" default="camera" doc="topic namespace of the driver"/>
  <arg name="rgb_topic" default="$(arg camera)/rgb/image_raw" doc="colour topic (TUM bags: camera/rgb/image_color)"/>
  <arg name="depth_topic" default="$(arg camera)/depth_registered/image_raw" doc="registered depth topic, 16UC1/mono16 mm or 32FC1 m (TUM bags: camera/depth/image; openni2_launch: also camera/depth_registered/hw_registered/image_rect)"/>
  <arg name="camera_info_topic" default="$(arg camera)/rgb/camera_info" doc="camera_info of the colour camera"/>
  <arg name="device_mode" default="" doc="WIDTHxHEIGHT@FPS; empty = 640x480@30"/>
  <arg name="rgb_camera_info" default="" doc="camera_info YAML of the colour camera"/>
  <arg name="depth_camera_info" default="" doc="camera_info YAML of the depth camera (freenect)"/>
  <arg name="mode" default="manual" doc="view selection: manual (service capture_view or a key press), every_n or interval"/>
  <arg name="every_n" default="30" doc="with mode every_n: take every n-th synchronised frame"/>
  <arg name="interval" default="1.0" doc="with mode interval: seconds between views"/>
  <arg name="views" default="24" doc="view budget; scan/complete is published when it is reached"/>
  <arg name="denoise_method" default="trilateral" doc="trilateral (thesis ch. 4), jbf, guided, bicubic, median or none"/>
  <arg name="superres_factor" default="1" doc="depth super-resolution factor: 1 (pass through), 2 or 4"/>
  <arg name="output_dir" default="$(env HOME)/.ros/kinect3d" doc="where the modeling node writes model.ply, model_cloud.ply, poses.txt"/>
  <arg name="rviz" default="false" doc="start rviz with the kinect3d view of every stage"/>
  <arg name="manager" default="" doc="nodelet manager name: the stages run as nodelets in one process; empty: one process per stage"/>

  <!-- Wall time: a master kept from an earlier replay.launch still holds use_sim_time true, and under it
       the nodes would wait for a /clock no one publishes. -->
  <param name="use_sim_time" value="false"/>

  <include file="$(find kinect3d)/launch/includes/capture.launch.xml">
    <arg name="backend" value="$(arg backend)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="mode" value="$(arg device_mode)"/>
    <arg name="rgb_camera_info" value="$(arg rgb_camera_info)"/>
    <arg name="depth_camera_info" value="$(arg depth_camera_info)"/>
  </include>

  <include file="$(find kinect3d)/launch/includes/pipeline.launch.xml">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="rgb_topic" value="$(arg rgb_topic)"/>
    <arg name="depth_topic" value="$(arg depth_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="every_n" value="$(arg every_n)"/>
    <arg name="interval" value="$(arg interval)"/>
    <arg name="views" value="$(arg views)"/>
    <arg name="denoise_method" value="$(arg denoise_method)"/>
    <arg name="superres_factor" value="$(arg superres_factor)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find kinect3d)/launch/config/kinect3d.rviz">
    <!-- Mesa llvmpipe (software GL: Xvfb, no GPU) rasterising in worker threads corrupts the heap when rviz
         resizes its image panels at start-up (README "rviz"): rasterise in rviz's own thread. -->
    <env name="LP_NUM_THREADS" value="0"/>
  </node>
</launch>
