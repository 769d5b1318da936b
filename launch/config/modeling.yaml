# modeling (src/nodes/modeling_node.cpp): thesis 3.3, fusion, MLS (eq. 3.5) and the coloured mesh
# (kinect3d_modeling/model_builder.h), written as model.ply, model_cloud.ply and poses.txt.
# output_dir is set by the launch files (arg output_dir, default ~/.ros/kinect3d).
formats: [ply, cloud_ply]        # any of ply (mesh, vertex colours), obj, pcd, cloud_ply (model_cloud.ply)
build_on_final: true             # build and write when global_alignment publishes the final poses
save_on_shutdown: true           # on Ctrl-C, build and write the views received since the last build
progress_voxel: 0.003            # m, voxel of the model/cloud shown while views arrive
marker_max_triangles: 300000     # model/mesh shows every k-th triangle above this (the files keep all)
sensor: kinect1                  # noise model weighting each point (1 / sigma^2): kinect1, kinect2
mesher: gp3                      # gp3 (small holes closed) or poisson (watertight); tsdf needs depth images
fusion_voxel: 0.001              # m, points of overlapping views within one voxel are averaged (weighted)
mls_radius: 0.006                # m, MLS neighbourhood (< 0 skips MLS)
mls_polynomial_order: 2          # order of the MLS polynomial g
mesh_max_edge: 0.008             # m, longest triangle edge
mesh_mu: 2.8                     # edge length relative to the local point spacing
outlier_neighbours: 16           # statistical outlier removal (0 skips it)
outlier_stddev: 2.5
