# kinect3d_modeling: ROS-free stage library (see DESIGN.md section 1). Sources arrive with the stage's issue.
