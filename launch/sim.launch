<?xml version="1.0"?>
<!-- A scan without a Kinect: a mesh (or a built-in object) on a virtual turntable, rendered with a
     Kinect v1/v2 noise model (`kinect3d simulate`), then streamed by the driver's sim backend as a live
     camera through the whole graph, with rviz.
       roslaunch kinect3d sim.launch mesh:=$HOME/bunny.ply up:=y
       roslaunch kinect3d sim.launch mesh:=obj_000001.ply scale:=0.001 views:=30 rviz:=false
       roslaunch kinect3d sim.launch                     (the built-in printed box)
     The turntable turns 360/views degrees per frame; the driver plays one frame every 1/rate s and the
     view selector takes each one. The scan folder (ground truth: poses.txt, reference.ply) is
     rewritten at each start. -->
<launch>
  <arg name="mesh" default="" doc="PLY or OBJ mesh of the object (no commas in the path); empty = the built-in `object`"/>
  <arg name="object" default="box" doc="built-in object when mesh is empty: box, mug, cylinder, plain-cylinder"/>
  <arg name="scale" default="1.0" doc="mesh units to metres (0.001 for a mesh in millimetres, e.g. LINEMOD)"/>
  <arg name="up" default="z" doc="mesh axis pointing up: x, y, z, -x, -y, -z"/>
  <arg name="views" default="24" doc="turntable steps in one turn, each one a view"/>
  <arg name="sensor" default="kinect1" doc="noise model: kinect1 (640x480), kinect2 (512x424) or ideal"/>
  <arg name="distance" default="0.8" doc="camera to the object's mid-height (m)"/>
  <arg name="rate" default="2.0" doc="frames per second the virtual camera streams"/>
  <arg name="scan" default="$(env HOME)/.ros/kinect3d_sim/scan" doc="where the simulated frames and their ground truth are written"/>
  <arg name="output_dir" default="$(env HOME)/.ros/kinect3d" doc="where the modeling node writes model.ply, model_cloud.ply, poses.txt"/>
  <arg name="denoise_method" default="trilateral" doc="trilateral (thesis ch. 4), jbf, guided, bicubic, median or none"/>
  <arg name="rviz" default="true" doc="start rviz with the kinect3d view of every stage"/>

  <arg name="object_options" value="$(eval ('--mesh,' + arg('mesh') + ',--scale,' + str(arg('scale')) + ',--up,' + arg('up')) if arg('mesh') else ('--object,' + arg('object')))"/>

  <!-- Wall time: a master kept from an earlier replay.launch still holds use_sim_time true, and under it
       the nodes would wait for a /clock no one publishes. -->
  <param name="use_sim_time" value="false"/>

  <node pkg="kinect3d" type="driver" name="driver" output="screen" required="true"
        launch-prefix="bash $(find kinect3d)/scripts/with_simulated_scan.sh $(arg scan) $(arg object_options),--views,$(arg views),--sensor,$(arg sensor),--distance,$(arg distance)">
    <rosparam command="load" file="$(find kinect3d)/launch/config/driver.yaml"/>
    <param name="backend" value="sim"/>
    <param name="device" value="$(arg scan)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="realtime" value="true"/>
    <!-- the turntable starts when the view selector listens -->
    <param name="wait_for_subscribers" value="true"/>
  </node>

  <include file="$(find kinect3d)/launch/includes/pipeline.launch.xml">
    <arg name="mode" value="every_n"/>
    <arg name="every_n" value="1"/>
    <arg name="views" value="$(arg views)"/>
    <arg name="denoise_method" value="$(arg denoise_method)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find kinect3d)/launch/config/kinect3d.rviz">
    <!-- Mesa llvmpipe (software GL: Xvfb, no GPU) rasterising in worker threads corrupts the heap when rviz
         resizes its image panels at start-up (README "rviz"): rasterise in rviz's own thread. -->
    <env name="LP_NUM_THREADS" value="0"/>
  </node>
</launch>
