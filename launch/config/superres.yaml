# superres (src/nodes/superres_node.cpp): depth super-resolution, thesis chapter 5
# (kinect3d_denoise/depth_super_resolution.h). kinect3d/RGBDView in on `denoised`, out on `superres`.
# The same names are `kinect3d superres` options (and `kinect3d bench superres` options, but factor).
# Read once at start.
method: edge                  # edge (robust colour+depth guided WLS, edges kept) | bicubic | jbu | guided
factor: 2                     # 1 = pass through, 2 (thesis ch. 5) or 4: output = factor x input per side
depth_encoding: 32FC1         # depth of the published views: 32FC1 metres or 16UC1 mm
# edge: robust weighted least squares (static colour x dynamic depth guidance, Ham et al. 2018),
# separable solver (Min et al. 2014)
lambda: 300.0                 # smoothness weight
color_sigma: 5.0              # static guidance: RGB distance (0-255) at which a link weighs 1/e
depth_sigma: 0.0              # dynamic guidance sigma in depth units (m); 0 = automatic ...
depth_sigma_per_noise: 0.3    # ... this x the noise sigma estimated from the input depth
reweighting_iterations: 3     # majorise-minimise steps after the colour-only solve
solver_passes: 3              # passes T of the separable solver
slope_lambda: 1000.0          # smoothing of the slope field that keeps slanted surfaces planar (0 = off)
slope_solve_lambda: 1000.0    # smoothness weight of the slope-compensated solve
slope_rounds: 1               # slope estimation rounds
slope_outlier_sigma_per_depth_sigma: 3.0  # data slopes off by more than this x depth_sigma are ignored
slope_solver_passes: 1        # solver passes for the slope field
edge_band_radius_lr: 0.5      # band around the clean depth edges E, low-resolution px ...
edge_min_jump_per_noise: 5.0  # ... only where the low-res 3x3 depth range exceeds this x the noise sigma ...
edge_data_weight: 0.3         # ... where the bicubic data (interpolated across the edge) weighs this much ...
edge_median_radius_lr: 1.5    # ... and each pixel finally takes the weighted median of the pixels outside the band
                              # within this radius (low-res px)
edge_median_min_jump_per_depth_sigma: 10.0 # band windows spanning less than this x depth_sigma are left as solved
edge_median_color_sigma: 10.0 # colour sigma (0-255) of that median
# baselines
jbu_radius: 2                 # joint bilateral upsampling: window radius, low-resolution px
jbu_spatial_sigma: 1.0        # low-resolution px
jbu_color_sigma: 10.0         # RGB distance (0-255)
guided_radius: 4              # guided filter after bicubic: radius, high-resolution px
guided_eps: 100.0             # regularisation, colour (0-255) units squared
