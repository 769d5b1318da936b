<?xml version="1.0"?>
<!-- Replays a recorded scan (our driver topics or openni2_launch's) through the pipeline:
     roslaunch kinect3d replay.launch bag:=/path/scan.bag
     use_sim_time is set before any node starts and the bag plays with clock. -->
<launch>
  <arg name="bag" doc="rosbag with camera/rgb/image_raw, camera/depth_registered/image_raw and their camera_info"/>
  <arg name="rate" default="1.0" doc="playback rate passed to rosbag play -r"/>
  <arg name="start_delay" default="5.0" doc="seconds rosbag play waits so every node has subscribed"/>
  <arg name="camera" default="camera" doc="namespace of the camera topics in the bag"/>
  <arg name="rgb_topic" default="$(arg camera)/rgb/image_raw" doc="colour topic (TUM bags: camera/rgb/image_color)"/>
  <arg name="depth_topic" default="$(arg camera)/depth_registered/image_raw" doc="registered depth topic, 16UC1/mono16 mm or 32FC1 m (TUM bags: camera/depth/image; openni2_launch: also camera/depth_registered/hw_registered/image_rect)"/>
  <arg name="camera_info_topic" default="$(arg camera)/rgb/camera_info" doc="camera_info of the colour camera"/>
  <arg name="mode" default="every_n" doc="view selection mode (manual, every_n, interval)"/>
  <arg name="every_n" default="1" doc="with mode every_n: take every n-th frame of the bag"/>
  <arg name="views" default="75" doc="view budget; the end of the bag also completes the scan"/>
  <arg name="denoise_method" default="trilateral" doc="trilateral, jbf, guided, bicubic, median or none"/>
  <arg name="superres_factor" default="1" doc="1 (off), 2 or 4"/>
  <arg name="output_dir" default="$(env HOME)/.ros/kinect3d" doc="where the modeling node writes model.ply, model_cloud.ply, poses.txt"/>
  <arg name="rviz" default="false" doc="start rviz with the kinect3d view of every stage"/>
  <arg name="manager" default="" doc="nodelet manager name: the stages run as nodelets in one process; empty: one process per stage"/>
  <arg name="idle_timeout" default="5.0" doc="wall-clock seconds of silence on /clock that end the scan (rosbag play exited: the bag ended); a slow rate or a paused bag keeps the clock going"/>
  <arg name="player_prefix" default="" doc="launch-prefix of rosbag play (the tests write the bag first)"/>
  <arg name="rviz_prefix" default="" doc="launch-prefix of rviz, e.g. a script giving it a virtual display (test/scripts/with_xvfb.sh)"/>

  <param name="use_sim_time" value="true"/>

  <node pkg="rosbag" type="play" name="player" output="screen" launch-prefix="$(arg player_prefix)"
        args="--clock -d $(arg start_delay) -r $(arg rate) $(arg bag)"/>

  <include file="$(find kinect3d)/launch/includes/pipeline.launch.xml">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="rgb_topic" value="$(arg rgb_topic)"/>
    <arg name="depth_topic" value="$(arg depth_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="every_n" value="$(arg every_n)"/>
    <arg name="views" value="$(arg views)"/>
    <arg name="denoise_method" value="$(arg denoise_method)"/>
    <arg name="superres_factor" value="$(arg superres_factor)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
  </include>
  <param name="view_selector/idle_timeout" value="$(arg idle_timeout)"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find kinect3d)/launch/config/kinect3d.rviz"
        launch-prefix="$(arg rviz_prefix)">
    <!-- Mesa llvmpipe (software GL: Xvfb, no GPU) rasterising in worker threads corrupts the heap when rviz
         resizes its image panels at start-up (README "rviz"): rasterise in rviz's own thread. -->
    <env name="LP_NUM_THREADS" value="0"/>
  </node>
</launch>
