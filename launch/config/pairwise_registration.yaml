# pairwise_registration (src/nodes/pairwise_registration_node.cpp): thesis 3.2.2 coarse-to-fine
# registration of each view against the combined model (kinect3d_registration/incremental_registration.h).
# The same names are `kinect3d register` options.
input_topic: superres          # kinect3d/RGBDView input (superres -> here; use denoised/segmented to skip stages)
publish_camera_tf: true        # live camera pose on /tf at each registered view's stamp: object -> root of the camera's tf tree (camera_link)
recover_wait: 2.0              # s to wait at start for modeling's model/registered_views (a respawn mid-scan continues the scan); 0: never
state_dir: ""                  # where the input views of the last merged views are saved for a respawn ("": $ROS_HOME/kinect3d/pairwise_registration_state)
target: model                  # model (combined cloud of the views so far, as the thesis) | previous (view-to-view)
coarse: sift                   # sift (SIFT + RANSAC, 3.2.2.1) | fpfh (geometry only) | none (start from the previous pose)
fine: icp-sift                 # icp-sift (ICP with the SIFT term, 3.2.2.2) | icp (point-to-point, eqs. 3.1-3.2) | point-to-plane
metric: point-to-plane         # metric of icp-sift's structural term: point-to-plane | point-to-point
sensor: kinect1                # depth noise model that sets the RANSAC threshold: kinect1 | kinect2
fpfh_fallback: true            # FPFH + sample consensus when SIFT finds too few inliers (textureless / no colour)
voxel_size: 0.002              # view cloud voxel (m), about the Kinect v1 depth step at 0.8 m
model_voxel_size: 0.002        # combined model voxel (m)
sift_ratio: 0.8                # Lowe's ratio test
sift_contrast_threshold: 0.02  # OpenCV SIFT contrast threshold (Lowe's 0.04 leaves too few keypoints on a small object)
sift_min_object_size_px: 120.0 # SIFT runs on an enlarged image when the object's mask box is smaller (px); 0 = never
guided_matching: true          # too few SIFT inliers: 2nd round with matches guided by the turntable's motion prediction
warped_matching: true          # ... and with the recent views warped to the predicted pose (foreshortened faces)
ransac_inlier_sigmas: 3.0      # RANSAC inlier threshold in sigmas of the pair's depth noise
min_sift_inliers: 12           # fewer RANSAC inliers -> FPFH fallback (or failure)
max_iterations: 30             # ICP iterations
initial_feature_weight: 0.8    # w_0 of Eq. F2 (share of the SIFT term at the first iteration)
min_feature_weight: 0.5        # w_min of Eq. F2 (it keeps deciding motions the surface leaves free)
weight_decay_iterations: 2.0   # k_w of Eq. F2
min_fitness: 0.25              # plausibility: fraction of the view within 5 mm of the model
max_rmse: 0.004                # plausibility: RMSE of those points (m)
min_constraint_ratio: 0.01     # plausibility: Eq. D1 (0 = some motion left undetermined, e.g. a plain cylinder)
max_view_rotation_deg: 60.0    # plausibility: largest turn between a view and its reference
