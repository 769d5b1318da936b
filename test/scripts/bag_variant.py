#!/usr/bin/python3
"""Rewrites a bag of driver topics (`kinect3d simulate --bag`) as another driver's or dataset's bag, or
with faults in the middle, then runs the rest of its command line (a launch-prefix for rosbag play).

  bag_variant.py IN.bag OUT.bag VARIANT [command ...]

VARIANT:
  tum_bgr8, tum_rgb8  TUM RGB-D layout: /camera/rgb/image_color (bgr8 or rgb8), /camera/depth/image
                      (32FC1 metres, NaN = no reading), /camera/rgb/camera_info, /camera/depth/camera_info
  openni2_rect        openni2_launch's rectified metric depth: /camera/rgb/image_rect_color,
                      /camera/depth_registered/hw_registered/image_rect (32FC1 metres)
  mono16              the driver topics with the depth's encoding mono16 (millimetres)
  faults              the driver topics with, in the middle of the scan: frame 3 without its depth,
                      frame 7 without camera_info, frame 11's depth 320x240 (a size mismatch), frame 15
                      dropped on every topic (a scan of at least 18 views)
/tf_static is copied as it is (latched).
"""
import array
import math
import os
import sys

import rosbag
import rospy
from std_msgs.msg import Empty

RGB_IN = "/camera/rgb/image_raw"
DEPTH_IN = "/camera/depth_registered/image_raw"
INFO_IN = "/camera/rgb/camera_info"
DEPTH_INFO_IN = "/camera/depth_registered/camera_info"


def swap_rb(msg):
    """rgb8 <-> bgr8 in place (rows without padding)."""
    data = bytes(msg.data)
    out = bytearray(data)
    out[0::3], out[2::3] = data[2::3], data[0::3]
    msg.data = bytes(out)


def to_metres(msg):
    """16UC1 millimetres -> 32FC1 metres, 0 -> NaN (as TUM's and depth_image_proc's float depth)."""
    mm = array.array("H")
    mm.frombytes(bytes(msg.data))
    if sys.byteorder != "little":
        mm.byteswap()
    metres = array.array("f", (v * 0.001 if v else math.nan for v in mm))
    msg.encoding = "32FC1"
    msg.step = msg.width * 4
    msg.is_bigendian = 0
    msg.data = metres.tobytes()


def halve(msg):
    """Every other row and column of a 16UC1 image: a depth image of half the colour's size."""
    mm = array.array("H")
    mm.frombytes(bytes(msg.data))
    w, h = msg.width, msg.height
    out = array.array("H")
    for r in range(0, h, 2):
        out.extend(mm[r * w:(r + 1) * w:2])
    msg.width, msg.height, msg.step = w // 2, h // 2, (w // 2) * 2
    msg.data = out.tobytes()


def rewrite(path_in, path_out, variant):
    frame_of = {}  # stamp -> frame index, in the order of the colour images
    last_t = None
    with rosbag.Bag(path_in) as bag_in, rosbag.Bag(path_out, "w") as bag_out:
        for topic, msg, t, header in bag_in.read_messages(return_connection_header=True):
            last_t = t if last_t is None or t > last_t else last_t
            if topic == "/tf_static":
                bag_out.write(topic, msg, t, connection_header=header)
                continue
            stamp = msg.header.stamp.to_nsec()
            if topic == RGB_IN and stamp not in frame_of:
                frame_of[stamp] = len(frame_of)
            frame = frame_of.get(stamp, -1)
            out_topic = topic
            if variant in ("tum_bgr8", "tum_rgb8"):
                out_topic = {RGB_IN: "/camera/rgb/image_color", DEPTH_IN: "/camera/depth/image",
                             INFO_IN: "/camera/rgb/camera_info", DEPTH_INFO_IN: "/camera/depth/camera_info"}[topic]
                if topic == RGB_IN and variant == "tum_bgr8":
                    swap_rb(msg)
                    msg.encoding = "bgr8"
                if topic == DEPTH_IN:
                    to_metres(msg)
            elif variant == "openni2_rect":
                out_topic = {RGB_IN: "/camera/rgb/image_rect_color",
                             DEPTH_IN: "/camera/depth_registered/hw_registered/image_rect"}.get(topic, topic)
                if topic == DEPTH_IN:
                    to_metres(msg)
            elif variant == "mono16":
                if topic == DEPTH_IN:
                    msg.encoding = "mono16"
            elif variant == "faults":
                if frame == 15:
                    continue
                if frame == 3 and topic == DEPTH_IN:
                    continue
                if frame == 7 and topic == INFO_IN:
                    continue
                if frame == 11 and topic == DEPTH_IN:
                    halve(msg)
            else:
                raise SystemExit("bag_variant.py: unknown variant '%s'" % variant)
            bag_out.write(out_topic, msg, t)
        # rosbag play exits right after publishing its last message, and that message can be lost with its
        # connection (bag_variant_faults: the last frame's camera_info, 19 of 20 views in 1 run of 2). A message
        # on a topic nobody reads, 1 s after the last frame, keeps the player (and /clock) up until the last
        # frame is delivered; the expected views are unchanged.
        if last_t is not None:
            bag_out.write("/kinect3d_test/bag_end", Empty(), last_t + rospy.Duration(1.0))
    if variant == "faults" and len(frame_of) < 18:
        raise SystemExit("bag_variant.py: the faults variant needs a scan of at least 18 views (%s has %d)" %
                         (path_in, len(frame_of)))


def main():
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    rewrite(sys.argv[1], sys.argv[2], sys.argv[3])
    if len(sys.argv) > 4:
        os.execvp(sys.argv[4], sys.argv[4:])


if __name__ == "__main__":
    main()
