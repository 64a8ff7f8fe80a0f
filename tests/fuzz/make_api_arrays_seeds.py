"""Writes the seed corpus of api_arrays_fuzzer (tests/fuzz/corpus/api_arrays/): a valid eye-in-hand
dataset of 4 views of a 4 x 4 grid, the same eye-to-hand with intrinsics and a hand-eye guess, one
with a NaN pose, and one with counts that differ. Run from the repository root:

  /usr/bin/python3 tests/fuzz/make_api_arrays_seeds.py
"""
import math
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "api_arrays")


def number(v):
    return struct.pack("<d", v)


def pose(angle, t):
    # the fuzzer's "rotation vector and translation" form (odd kind byte)
    return bytes([1]) + number(0.0) + number(0.0) + number(angle) + b"".join(number(x) for x in t)


def seed(flags, views, nan=False, short=False):
    out = bytes([flags]) + struct.pack("<HH", 648, 488)
    if flags & 2:
        out += b"".join(number(x) for x in (500.0, 500.0, 320.0, 240.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    if flags & 4:
        out += pose(0.1, (0.0, 0.0, 0.05))
    out += bytes([views])
    for v in range(views):
        kind = 64 | 1 | (128 if short and v == 0 else 0)
        out += bytes([kind])
        out += pose(float("nan") if nan and v == 1 else 0.3 * v, (0.05 * v, 0.0, 0.5))
        out += bytes([16])
        for i in range(16):
            out += bytes([(i % 4) + 16 * (i // 4)]) + struct.pack("<HH", 200 + 40 * (i % 4) + v, 150 + 40 * (i // 4))
    return out + number(0.5) + number(-1.0) + number(10.0) + number(2.0) + bytes([1])


os.makedirs(OUT, exist_ok=True)
for name, data in {"eye_in_hand": seed(0, 4), "eye_to_hand_intrinsics_guess": seed(1 | 2 | 4 | 16, 4),
                   "nan_pose": seed(0, 3, nan=True), "counts_differ": seed(8, 3, short=True)}.items():
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)
print("wrote", len(os.listdir(OUT)), "seeds to", OUT)
