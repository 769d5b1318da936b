# driver (src/nodes/driver_node.cpp): parameters, read once at start-up and logged.
backend: openni2        # openni2 | freenect | sim | dataset
device: ""              # openni2: device URI, "Dummy" or an .oni file ("" = first device); freenect: device
                        # index ("" = 0); sim: a `kinect3d simulate` views folder; dataset: views or TUM folder
camera: camera          # topic namespace and tf frame prefix (camera/rgb/..., camera_rgb_optical_frame)
mode: ""                # WIDTHxHEIGHT@FPS; "" = 640x480@30 when the device offers it, else its own mode.
                        # An unsupported mode is an error that lists the supported ones.
realtime: true          # recordings (.oni, fakenect, folders) at their own pace; false = as fast as possible
rate: 30.0              # sim / dataset playback rate (Hz)
rgb_camera_info: ""     # camera_info YAML (path or file:// URL) of the colour camera = the registered frames
depth_camera_info: ""   # camera_info YAML of the depth camera (freenect: used for registration)
grab_timeout: 1.0       # seconds one wait for a frame may take (the node stays responsive)
stall_timeout: 10.0     # a live device silent this long is an error and the node exits (0 = wait forever)
wait_for_subscribers: false  # hold the stream until rgb, depth and camera_info have subscribers (tests, sim)
start_delay: 0.0        # seconds to wait before streaming
