#!/usr/bin/env python3
"""Writes ROS 2 recordings for bag_read_benchmark's BM_ReadRecording: a
640 x 480 mono8 camera at 30 Hz (sensor_msgs/msg/Image, CDR) with /tf at
100 Hz, the hand still 1 s every 4 s, as a rosbag2 .db3 (Python's sqlite3)
and as an uncompressed MCAP file (its records written here: magic, header,
schemas, channels, messages, data end, footer). For speed only: the
correctness tests read the official writers' files (tests/data/ros2_bags).

  /usr/bin/python3 tests/benchmarks/make_ros2_benchmark_bags.py OUT_DIR SECONDS
"""
import math
import os
import sqlite3
import struct
import sys

WIDTH, HEIGHT = 640, 480


class Cdr:
    """Little-endian CDR (XCDR1): primitives aligned to their size."""

    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")

    def align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def u32(self, v):
        self.align(4)
        self.b += struct.pack("<I", v)

    def i32(self, v):
        self.align(4)
        self.b += struct.pack("<i", v)

    def f64(self, v):
        self.align(8)
        self.b += struct.pack("<d", v)

    def string(self, s):
        data = s.encode() + b"\x00"
        self.u32(len(data))
        self.b += data

    def header(self, t, frame):
        ns = round(t * 1e9)
        self.i32(ns // 1000000000)
        self.u32(ns % 1000000000)
        self.string(frame)


def hand(t):
    k, inside = divmod(t, 4.0)
    w = 0.0 if inside < 1.0 else min(1.0, (inside - 1.0) / 3.0)
    angle = 0.1 * (k + w * w * (3 - 2 * w))
    return (0.4, 0.02 * (k + w), 0.3), (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def messages(seconds):
    start = 100.0
    pixels = bytes((x * 7 + y * 13) % 256 for y in range(HEIGHT) for x in range(WIDTH))
    tf_tick, image_tick = 0, 0
    while True:
        t_tf = start + tf_tick / 100.0
        t_img = start + 0.013 + image_tick / 30.0
        if min(t_tf, t_img) > start + seconds:
            return
        if t_tf <= t_img:
            (x, y, z), (qx, qy, qz, qw) = hand(t_tf - start)
            c = Cdr()
            c.u32(1)
            c.header(t_tf, "base_link")
            c.string("tool0")
            for v in (x, y, z, qx, qy, qz, qw):
                c.f64(v)
            yield "/tf", t_tf, bytes(c.b)
            tf_tick += 1
        else:
            c = Cdr()
            c.header(t_img, "camera")
            c.u32(HEIGHT)
            c.u32(WIDTH)
            c.string("mono8")
            c.b.append(0)
            c.u32(WIDTH)
            c.u32(len(pixels))
            c.b += pixels
            yield "/camera/image_raw", t_img, bytes(c.b)
            image_tick += 1


TYPES = {"/tf": "tf2_msgs/msg/TFMessage", "/camera/image_raw": "sensor_msgs/msg/Image"}


def write_db3(path, seconds):
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.executescript("""
        CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
                            serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
        CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
                              data BLOB NOT NULL);
        CREATE INDEX timestamp_idx ON messages (timestamp ASC);
    """)
    ids = {}
    for i, (topic, kind) in enumerate(TYPES.items(), 1):
        ids[topic] = i
        db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (i, topic, kind))
    for topic, t, data in messages(seconds):
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (ids[topic], round(t * 1e9), data))
    db.commit()
    db.close()


def record(op, content):
    return struct.pack("<BQ", op, len(content)) + content


def mstring(s):
    data = s.encode()
    return struct.pack("<I", len(data)) + data


def write_mcap(path, seconds):
    with open(path, "wb") as f:
        f.write(b"\x89MCAP0\r\n")
        f.write(record(0x01, mstring("ros2") + mstring("make_ros2_benchmark_bags.py")))
        ids = {}
        for i, (topic, kind) in enumerate(TYPES.items(), 1):
            ids[topic] = i
            f.write(record(0x03, struct.pack("<H", i) + mstring(kind) + mstring("ros2msg") + struct.pack("<I", 0)))
            f.write(record(0x04, struct.pack("<HH", i, i) + mstring(topic) + mstring("cdr") + struct.pack("<I", 0)))
        for topic, t, data in messages(seconds):
            ns = round(t * 1e9)
            f.write(record(0x05, struct.pack("<HIQQ", ids[topic], 0, ns, ns) + data))
        f.write(record(0x0F, struct.pack("<I", 0)))
        f.write(record(0x02, struct.pack("<QQI", 0, 0, 0)))
        f.write(b"\x89MCAP0\r\n")


def main():
    out, seconds = sys.argv[1], float(sys.argv[2])
    os.makedirs(out, exist_ok=True)
    name = f"ros2_{int(seconds)}"
    write_db3(os.path.join(out, name + ".db3"), seconds)
    write_mcap(os.path.join(out, name + ".mcap"), seconds)
    print(f"{out}/{name}.db3, {out}/{name}.mcap")


if __name__ == "__main__":
    main()
