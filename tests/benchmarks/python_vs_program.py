"""The Python module's calibrate against activecal_calibrate on the same 28-view chessboard
(tests/python/test_activecal.py's scene, seed 11): the same job, so the time should be the same.
Times the wall clock of each, `--repeats` times alternately, and prints the medians and their ratio.
Not run by ctest (speed is measured, never asserted).

  PYTHONPATH=build/python /usr/bin/python3 tests/benchmarks/python_vs_program.py [--repeats=7]
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import activecal  # noqa: E402
from test_activecal import chessboard_views  # noqa: E402

BIN = os.environ.get("ACTIVECAL_BIN", "build/bin")


def main():
    repeats = 7
    for arg in sys.argv[1:]:
        if arg.startswith("--repeats="):
            repeats = int(arg.split("=", 1)[1])
    obj, img, poses = chessboard_views(28, 0.3, seed=11)
    python_s, program_s = [], []
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "data")
        activecal.write_dataset(activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024)),
                                data)
        for _ in range(repeats):
            start = time.perf_counter()
            # What a Python user runs: the arrays in, the result out.
            dataset = activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024))
            result = activecal.calibrate(dataset)
            python_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            subprocess.run([os.path.join(BIN, "activecal_calibrate"), "--dataset=" + data,
                            "--out=" + os.path.join(tmp, "result.yaml")], check=True, capture_output=True)
            program_s.append(time.perf_counter() - start)
    p, q = statistics.median(python_s), statistics.median(program_s)
    print("28 views, %d repeats: python calibrate %.3f s (min %.3f), activecal_calibrate %.3f s (min %.3f); "
          "ratio %.3f; RMS %.3f px" % (repeats, p, min(python_s), q, min(program_s), p / q,
                                       result.reprojection_rms_px))


if __name__ == "__main__":
    main()
