#!/usr/bin/env python3
"""What a user would run instead of activecal_import --source=rosbag: a
python3-rosbag (Debian's) loop over the image topic, camera_info and /tf of
the bags bag_read_benchmark writes, each message deserialised as rosbag's
generated classes do, the images' stamps read. Prints the bag's size, the
time and the rate; compare with bag_read_benchmark's bytes_per_second on the
same files (ACTIVECAL_BAG_BENCH_DIR).

  ACTIVECAL_BAG_BENCH_DIR=/tmp/bags build/bench/bag_read_benchmark
  /usr/bin/python3 tests/benchmarks/rosbag_python_reference.py /tmp/bags/*.bag
"""
import os
import sys
import time

import rosbag


def read(path):
    start = time.perf_counter()
    images = 0
    last = 0.0
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=["/camera/image_raw", "/camera/camera_info", "/tf",
                                                       "/tf_static"]):
            if topic == "/camera/image_raw":
                images += 1
                last = msg.header.stamp.to_sec()
    return time.perf_counter() - start, images, last


def main():
    for path in sys.argv[1:]:
        seconds, images, _ = read(path)
        size = os.path.getsize(path)
        print(f"{os.path.basename(path)}: {size / 1e6:.1f} MB, {images} images in {seconds:.2f} s: "
              f"{size / seconds / 1e6:.0f} MB/s")


if __name__ == "__main__":
    main()
