<?xml version="1.0"?>
<!-- The processing chain after the driver: view selection, segmentation, denoising,
     super-resolution, pairwise registration, global alignment and modeling (DESIGN.md section 2). Included by live.launch and
     replay.launch; each node reads its parameters from launch/config/<node>.yaml. -->
<launch>
  <arg name="camera" default="camera" doc="namespace of the driver topics (camera/rgb/..., camera/depth_registered/...)"/>
  <!-- Other drivers and datasets: their topics remapped onto view_selector's (README, "Bags from other drivers"). -->
  <arg name="rgb_topic" default="$(arg camera)/rgb/image_raw" doc="colour image (rgb8, bgr8, rgba8, bgra8, mono8); TUM: camera/rgb/image_color"/>
  <arg name="depth_topic" default="$(arg camera)/depth_registered/image_raw" doc="depth registered to the colour image (16UC1/mono16 mm, 32FC1 m); TUM: camera/depth/image"/>
  <arg name="camera_info_topic" default="$(arg camera)/rgb/camera_info" doc="camera_info of the colour camera"/>
  <arg name="mode" default="every_n" doc="view selection: manual (service capture_view or a key press), every_n or interval"/>
  <arg name="every_n" default="30" doc="with mode every_n: take every n-th synchronised frame"/>
  <arg name="interval" default="1.0" doc="with mode interval: seconds between views"/>
  <arg name="views" default="24" doc="view budget; scan/complete is published when it is reached"/>
  <arg name="denoise_method" default="trilateral" doc="trilateral (thesis ch. 4), jbf, guided, bicubic, median or none"/>
  <arg name="superres_factor" default="1" doc="depth super-resolution factor: 1 (pass through), 2 or 4"/>
  <arg name="output_dir" default="$(env HOME)/.ros/kinect3d" doc="where nodes write what they build"/>

  <node pkg="kinect3d" type="view_selector" name="view_selector" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/view_selector.yaml"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="every_n" value="$(arg every_n)"/>
    <param name="interval" value="$(arg interval)"/>
    <param name="views" value="$(arg views)"/>
    <param name="camera" value="$(arg camera)"/>
    <remap from="$(arg camera)/rgb/image_raw" to="$(arg rgb_topic)"/>
    <remap from="$(arg camera)/depth_registered/image_raw" to="$(arg depth_topic)"/>
    <remap from="$(arg camera)/rgb/camera_info" to="$(arg camera_info_topic)"/>
  </node>

  <node pkg="kinect3d" type="segmentation" name="segmentation" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/segmentation.yaml"/>
  </node>

  <node pkg="kinect3d" type="denoise" name="denoise" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/denoise.yaml"/>
    <param name="method" value="$(arg denoise_method)"/>
  </node>

  <node pkg="kinect3d" type="superres" name="superres" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/superres.yaml"/>
    <param name="factor" value="$(arg superres_factor)"/>
  </node>

  <node pkg="kinect3d" type="pairwise_registration" name="pairwise_registration" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/pairwise_registration.yaml"/>
  </node>

  <node pkg="kinect3d" type="global_alignment" name="global_alignment" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/global_alignment.yaml"/>
  </node>

  <!-- On Ctrl-C the modeling node builds and writes the views not yet built (save_on_shutdown). -->
  <node pkg="kinect3d" type="modeling" name="modeling" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/modeling.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>
</launch>
