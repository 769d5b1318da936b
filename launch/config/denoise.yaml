# denoise (src/nodes/denoise_node.cpp): depth hole filling and denoising, thesis chapter 4
# (kinect3d_denoise/depth_denoiser.h). The same names are `kinect3d denoise` options and
# dynamic_reconfigure parameters (cfg/Denoise.cfg). Defaults are the thesis' values.
method: trilateral            # trilateral (ch. 4) | jbf | guided | bicubic | median | none (pass through)
mask_dilation: 7              # with a segmentation mask, holes are filled within it dilated by this square (px)
fill_beyond_readings: false   # without a mask: also fill the border band outside the valid readings' box (no depth beyond it)
depth_encoding: 32FC1         # depth of the published views: 32FC1 metres or 16UC1 mm
# clean depth edges (4.2.1 - 4.2.3)
canny_sigma: 0.1              # Gaussian sigma before Canny on colour and on depth
canny_low: 0.01               # Canny hysteresis thresholds, fractions of the strongest gradient
canny_high: 0.1
adaptive_in_holes: true       # colour Canny thresholds inside a hole scale with its colour variance ...
hole_variance_scale: 1.0      # ... as this * var(hole) / var(image) ...
hole_min_threshold_scale: 0.05  # ... but not below this fraction of the global thresholds
depth_median_size: 5          # median filter before depth Canny (1, 3 or 5)
hole_window: 9                # m of Eq. 4.1
hole_sigma: 1.0               # sigma_m of Eq. 4.1 (px)
hole_threshold: 0.055         # th of Eq. 4.1: Gaussian-weighted hole count below which an edge is a boundary
plane_window: 21              # h of Eq. 4.3, grown by 2 ...
plane_max_window: 61          # ... up to this ...
plane_min_valid_fraction: 0.8 # ... until this fraction of the window is non-hole
plane_variance_threshold: 0.09  # t of Eq. 4.5, in depth quantisation steps squared
quantisation_step_per_m2: 0.00285  # Kinect v1 depth step = this * z^2 (m), the unit of t
# hole filling (4.2.4, Algorithm 4.1) and denoising
spatial_sigma: 1.0            # sigma_d of Eq. 4.8 (px)
color_epsilon: 0.1            # epsilon of Eq. 4.10, RGB distance with channels in [0, 1]
fill_window: 7                # initial n of Algorithm 4.1, grown by 2 ...
fill_max_window: 15           # ... up to this ...
fill_min_known_fraction: 0.8  # ... until this fraction of the window is known
denoise_valid: true           # also denoise valid pixels in homogeneous regions (edge-aware, 4.4)
denoise_window: 3             # window of that denoising
# baselines
median_window: 5
jbf_diameter: 9
jbf_sigma_color: 20.0         # 8-bit colour units
jbf_sigma_space: 3.0          # px
guided_radius: 4              # px
guided_eps: 0.001             # guide in [0, 1]
