<?xml version="1.0"?>
<!-- The processing chain after the driver: view selection, segmentation, denoising,
     super-resolution, pairwise registration, global alignment and modeling (DESIGN.md section 2). Included by live.launch and
     replay.launch; each node reads its parameters from launch/config/<node>.yaml. Every node respawns when
     it dies (README "Faults mid-scan": what survives which kill). With manager:=NAME the stages run as
     nodelets (kinect3d/DenoiseNodelet, ...: the same code, src/ros/stage.h) in one manager process, loaded
     without a bond (a bond's heartbeat runs on sim time and breaks when a replayed bag ends); a stage that
     crashes then takes the manager and every stage with it, so the launch ends (required). -->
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
  <arg name="manager" default="" doc="nodelet manager to run the stages in (one process, views passed as pointers; it is started here); empty: one process per stage"/>

  <node if="$(eval manager != '')" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
        required="true">
    <param name="num_worker_threads" value="8"/>
  </node>

  <node name="view_selector" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'view_selector' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/ViewSelectorNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/view_selector.yaml"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="every_n" value="$(arg every_n)"/>
    <param name="interval" value="$(arg interval)"/>
    <param name="views" value="$(arg views)"/>
    <param name="camera" value="$(arg camera)"/>
    <remap from="$(arg camera)/rgb/image_raw" to="$(arg rgb_topic)"/>
    <remap from="$(arg camera)/depth_registered/image_raw" to="$(arg depth_topic)"/>
    <remap from="$(arg camera)/rgb/camera_info" to="$(arg camera_info_topic)"/>
    <!-- Set when the launch starts, not on a respawn: a respawned view_selector numbers on from here. -->
    <param name="scan_views_taken" value="0"/>
  </node>

  <node name="segmentation" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'segmentation' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/SegmentationNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/segmentation.yaml"/>
  </node>

  <node name="denoise" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'denoise' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/DenoiseNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/denoise.yaml"/>
    <param name="method" value="$(arg denoise_method)"/>
  </node>

  <node name="superres" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'superres' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/SuperresNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/superres.yaml"/>
    <param name="factor" value="$(arg superres_factor)"/>
  </node>

  <node name="pairwise_registration" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'pairwise_registration' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/PairwiseRegistrationNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/pairwise_registration.yaml"/>
  </node>

  <node name="global_alignment" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'global_alignment' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/GlobalAlignmentNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/global_alignment.yaml"/>
  </node>

  <!-- On Ctrl-C the modeling node builds and writes the views not yet built (save_on_shutdown). -->
  <node name="modeling" pkg="$(eval 'kinect3d' if manager == '' else 'nodelet')"
        type="$(eval 'modeling' if manager == '' else 'nodelet')"
        args="$(eval '' if manager == '' else 'load kinect3d/ModelingNodelet ' + manager + ' --no-bond')"
        output="screen" respawn="$(eval manager == '')" respawn_delay="1">
    <rosparam command="load" file="$(find kinect3d)/launch/config/modeling.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>
</launch>
