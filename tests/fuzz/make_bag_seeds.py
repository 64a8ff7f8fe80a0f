#!/usr/bin/env python3
"""Writes the bag reader fuzzer's seed corpus (tests/fuzz/corpus/bag_reader/)
with Debian's python3-rosbag: small ROS 1 bags of a hand that stops and
moves (/tf at 50 Hz, /tf_static, a 16 x 12 camera at 10 Hz, camera_info),
raw mono8 and PNG-compressed images, uncompressed, bz2 and lz4 chunks.

  /usr/bin/python3 tests/fuzz/make_bag_seeds.py tests/fuzz/corpus/bag_reader
"""
import math
import os
import struct
import sys
import zlib

import rosbag
import rospy
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from tf2_msgs.msg import TFMessage


def png_bytes(width, height, pixels):
    """A grey 8-bit PNG, written with zlib (no imaging package needed)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    rows = b"".join(b"\x00" + bytes(pixels[y * width:(y + 1) * width]) for y in range(height))
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")


def hand(t):
    """Still for 0.5 s, moving for 0.5 s, turning about z."""
    k, inside = divmod(t, 1.0)
    w = 0.0 if inside < 0.5 else (inside - 0.5) / 0.5
    angle = 0.2 * (k + w * w * (3 - 2 * w))
    return (0.3 + 0.01 * (k + w), 0.1, 0.4), (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def transform(parent, child, t, translation, rotation):
    m = TransformStamped()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = parent
    m.child_frame_id = child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = translation
    m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = rotation
    return m


def write(path, compressed_images, compression):
    width, height = 16, 12
    with rosbag.Bag(path, "w", compression=compression) as bag:
        start = 10.0
        bag.write("/tf_static", TFMessage([transform("world", "base_link", start, (0, 0, 0), (0, 0, 0, 1))]),
                  rospy.Time.from_sec(start))
        for i in range(0, 151):
            t = start + i / 50.0
            translation, rotation = hand(t - start)
            bag.write("/tf", TFMessage([transform("base_link", "tool0", t, translation, rotation)]),
                      rospy.Time.from_sec(t))
            if i % 5 == 2:
                stamp = rospy.Time.from_sec(t)
                pixels = [(x * 16 + y * 7 + i) % 256 for y in range(height) for x in range(width)]
                if compressed_images:
                    m = CompressedImage()
                    m.format = "png"
                    m.data = png_bytes(width, height, pixels)
                else:
                    m = Image()
                    m.height, m.width, m.encoding, m.step = height, width, "mono8", width
                    m.data = bytes(pixels)
                m.header.stamp = stamp
                m.header.frame_id = "camera"
                bag.write("/camera/image_raw", m, stamp)
                info = CameraInfo()
                info.header.stamp = stamp
                info.width, info.height = width, height
                info.distortion_model = "plumb_bob"
                info.D = [0.0] * 5
                info.K = [20.0, 0, 8, 0, 20.0, 6, 0, 0, 1]
                bag.write("/camera/camera_info", info, stamp)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    write(os.path.join(out, "raw.bag"), False, "none")
    write(os.path.join(out, "png_bz2.bag"), True, "bz2")
    write(os.path.join(out, "raw_lz4.bag"), False, "lz4")


if __name__ == "__main__":
    main()
