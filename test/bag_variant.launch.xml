<?xml version="1.0"?>
<!-- Shared by the bag_variant_*.test rostests: simulates a small scan with its bag, rewrites the bag as
     `variant` (test/scripts/bag_variant.py), plays it with clock into the whole pipeline
     (launch/includes/pipeline.launch.xml) with the topic remaps a user gives replay.launch, and runs
     bag_variant_test (bag_variant_test.cpp) with the frames expected to become views and the warnings
     expected ("{i}" = frame i's stamp). -->
<launch>
  <arg name="variant"/>
  <arg name="scan" default="/tmp/kinect3d_bag_variant_$(arg variant)_$(anon scan)"/>
  <arg name="sim_options" default="--object,box,--views,8" doc="kinect3d simulate options, commas for spaces"/>
  <arg name="rgb_topic" default="camera/rgb/image_raw"/>
  <arg name="depth_topic" default="camera/depth_registered/image_raw"/>
  <arg name="camera_info_topic" default="camera/rgb/camera_info"/>
  <arg name="good_frames" doc="YAML list of the frame indices expected as views"/>
  <arg name="warnings" default="[]" doc="YAML list of strings view_selector must warn with"/>
  <arg name="expect_model" default="true"/>
  <arg name="manager" default="" doc="with expect_model: the stages as nodelets in this manager (pipeline.launch.xml); empty: processes"/>
  <arg name="rate" default="$(eval 1.0 if arg('expect_model') else 2.0)" doc="rosbag play -r (frames 1 s apart)"/>

  <param name="use_sim_time" value="true"/>

  <node pkg="rosbag" type="play" name="player" output="screen"
        launch-prefix="bash $(find kinect3d)/test/scripts/with_simulated_scan.sh $(arg scan) $(arg sim_options),--bag,$(arg scan).bag /usr/bin/python3 $(find kinect3d)/test/scripts/bag_variant.py $(arg scan).bag $(arg scan)_$(arg variant).bag $(arg variant)"
        args="--clock -d 4 -r $(arg rate) $(arg scan)_$(arg variant).bag"/>

  <!-- With a model: the whole graph, as replay.launch passes the remaps on. -->
  <include if="$(arg expect_model)" file="$(find kinect3d)/launch/includes/pipeline.launch.xml">
    <arg name="rgb_topic" value="$(arg rgb_topic)"/>
    <arg name="depth_topic" value="$(arg depth_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="mode" value="every_n"/>
    <arg name="every_n" value="1"/>
    <arg name="views" value="75"/>
    <arg name="output_dir" value="$(arg scan)_model"/>
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <!-- Encodings only: view_selector alone, with pipeline.launch.xml's remaps (keeps CI short). -->
  <node unless="$(arg expect_model)" pkg="kinect3d" type="view_selector" name="view_selector" output="screen">
    <rosparam command="load" file="$(find kinect3d)/launch/config/view_selector.yaml"/>
    <param name="mode" value="every_n"/>
    <param name="every_n" value="1"/>
    <param name="views" value="75"/>
    <remap from="camera/rgb/image_raw" to="$(arg rgb_topic)"/>
    <remap from="camera/depth_registered/image_raw" to="$(arg depth_topic)"/>
    <remap from="camera/rgb/camera_info" to="$(arg camera_info_topic)"/>
  </node>

  <test test-name="bag_variant_$(arg variant)" pkg="kinect3d" type="bag_variant_test" time-limit="240.0">
    <param name="scan" value="$(arg scan)"/>
    <param name="bag" value="$(arg scan).bag"/>
    <rosparam param="good_frames" subst_value="true">$(arg good_frames)</rosparam>
    <rosparam param="warnings" subst_value="true">$(arg warnings)</rosparam>
    <param name="expect_model" value="$(arg expect_model)"/>
  </test>
</launch>
