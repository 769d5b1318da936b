<!-- The stages of the node graph as nodelets (src/ros/stage.h); each node executable loads its own. -->
<library path="lib/libkinect3d_nodelets">
  <class name="kinect3d/ViewSelectorNodelet" type="kinect3d::ViewSelectorNodelet" base_class_type="nodelet::Nodelet">
    <description>View selection (manual, every_n, interval) from the driver topics; publishes views and scan/complete.</description>
  </class>
  <class name="kinect3d/SegmentationNodelet" type="kinect3d::SegmentationNodelet" base_class_type="nodelet::Nodelet">
    <description>Green-screen segmentation of each view.</description>
  </class>
  <class name="kinect3d/DenoiseNodelet" type="kinect3d::DenoiseNodelet" base_class_type="nodelet::Nodelet">
    <description>Depth hole filling and denoising (thesis chapter 4) of each view.</description>
  </class>
  <class name="kinect3d/SuperresNodelet" type="kinect3d::SuperresNodelet" base_class_type="nodelet::Nodelet">
    <description>Depth super-resolution of each view.</description>
  </class>
  <class name="kinect3d/PairwiseRegistrationNodelet" type="kinect3d::PairwiseRegistrationNodelet" base_class_type="nodelet::Nodelet">
    <description>Incremental SIFT-ICP registration of each view against the model so far (thesis 3.2.2).</description>
  </class>
  <class name="kinect3d/GlobalAlignmentNodelet" type="kinect3d::GlobalAlignmentNodelet" base_class_type="nodelet::Nodelet">
    <description>Loop closure and error distribution once the scan is complete (thesis 3.2.3).</description>
  </class>
  <class name="kinect3d/ModelingNodelet" type="kinect3d::ModelingNodelet" base_class_type="nodelet::Nodelet">
    <description>Fusion, MLS smoothing and meshing of the registered views; writes the model (thesis 3.3).</description>
  </class>
</library>
