# view_selector (src/nodes/view_selector_node.cpp): parameters, read once at start-up and logged.
camera: camera          # namespace of the driver topics
mode: every_n           # manual (service capture_view, or space/enter in the terminal) | every_n | interval
every_n: 30             # every_n: take every n-th synchronised frame, starting with the first
interval: 1.0           # interval: seconds (frame stamps) between views
views: 24               # view budget; scan/complete is published when it is reached
max_interval: 0.02      # ApproximateTime: largest stamp spread (s) of an rgb/depth/camera_info set
sync_warning: 0.010     # warn when a pair's rgb and depth stamps differ by more than this (s)
queue_size: 10          # subscriber and synchroniser queue length
keyboard: true          # manual mode: read key presses when stdin is a terminal
idle_timeout: 5.0       # under /use_sim_time only: /clock silent this long (wall s) = the bag ended (0 = off); frames
                        # pausing (slow rate, paused bag, busy stages) never end a scan; live capture ends at the
                        # view budget, capture/finish, 'q', the driver's end_of_stream or Ctrl-C
depth_encoding: 32FC1   # depth of the published views: 32FC1 metres or 16UC1 mm (REP 118)
