# kinect3d_denoise: ROS-free stage library (see DESIGN.md section 1). Sources arrive with the stage's issue.
