# A view after pairwise registration: its cloud and its pose in the `object` frame.

# Stamp of the view; frame_id is "object".
std_msgs/Header header
# View index (as in RGBDView.view_id).
uint32 view_id
# The view's coloured partial cloud (x y z rgb normal), expressed in the view frame kinect3d_view_<k>.
sensor_msgs/PointCloud2 cloud
# Pose of the view's optical frame in the `object` frame (view -> object).
geometry_msgs/Pose pose
# How the pose was obtained; result.success false means the view is kept but not merged.
PairwiseRegistration result
