# segmentation (src/nodes/segmentation_node.cpp): green-screen segmentation, thesis 3.2.1
# (kinect3d_capture/green_screen_segmenter.h documents the thresholding function f(h, s, v)).
background_hue: 120.0     # screen hue h_bg in degrees (green)
auto_hue: false           # estimate h_bg from the image border instead
auto_hue_min: 60.0        # hues an estimate may take (yellow-green .. blue): wood, skin and red are
auto_hue_max: 270.0       # never taken for a screen
hue_tolerance: 30.0       # dh: background hue band is h_bg +- dh
min_saturation: 0.25      # s_min: greyer pixels (highlights, greys) are object
min_chroma: 0.06          # c_min on s*v: darker pixels have no reliable hue and are object
border_width: 0.05        # border band (fraction of the shorter side) that must show the screen
min_border_support: 0.5   # fraction of that band that must be background, else "no background found"
close_radius: 3           # radius (px) of the morphological closing that fills small holes
largest_component: true   # keep only the largest object component
min_object_fraction: 0.001  # smaller objects count as "no object"
on_failure: pass          # no background / no object: pass the view on unsegmented, or drop it
depth_encoding: 32FC1     # depth of the published views: 32FC1 metres or 16UC1 mm
