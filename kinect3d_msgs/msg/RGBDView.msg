# One captured view travelling between pipeline stages (RTAB-Map's RGBDImage pattern): colour,
# registered depth, optional object mask and the camera model, bundled so no stage re-synchronises.

# Stamp of the frame the view was taken from; frame_id is the camera optical frame (REP 103).
std_msgs/Header header
# Index of the view in the scan, 0-based, in capture order; view 0 defines the `object` frame.
uint32 view_id
# Intrinsics of rgb, depth and mask (all three share one registered pixel grid).
sensor_msgs/CameraInfo camera_info
# Colour image, rgb8 (bgr8 is accepted on input).
sensor_msgs/Image rgb
# Depth registered to rgb, REP 118: 16UC1 millimetres (0 invalid) or 32FC1 metres (NaN invalid).
sensor_msgs/Image depth
# Object mask, mono8, 255 = object, 0 = background; empty (width 0) when not segmented yet.
sensor_msgs/Image mask
# Processing steps applied so far, in order, e.g. ["segmentation", "denoise:trilateral"].
string[] steps
