"""The Python module (python/activecal): import, arrays in OpenCV's order, the result as numpy and
dicts, errors as activecal.Error, the GIL released while solving, and the same numbers as
activecal_calibrate on the same data (to 1e-12).

Run by ctest (Python.Module) with PYTHONPATH at build/python and ACTIVECAL_BIN at build/bin."""
import json
import os
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import activecal

BIN = os.environ.get("ACTIVECAL_BIN", "build/bin")


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def transform(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


HAND_FROM_CAMERA = transform(rotation([0.2, 1.0, 0.1], 0.3), [0.03, -0.05, 0.11])
TARGET_FROM_BASE = transform(rotation([0, 0, 1], 1.2), [0.1, -0.6, -0.3])
K = np.array([[1400.0, 0, 641.5], [0, 1395.0, 509.0], [0, 0, 1]])
DIST = np.array([-0.05, 0.02, 0, 0, 0])


def chessboard_views(views, noise_px, seed):
    """A 6 x 9 chessboard (25 mm) seen by a camera on a fixed arm's hand, from 0.45-0.65 m."""
    rng = np.random.default_rng(seed)
    board = np.array([[0.025 * j, 0.025 * i, 0.0] for i in range(6) for j in range(9)])
    centre = np.array([0.1, 0.0625, 0.0])
    object_points, image_points, poses = [], [], []
    for _ in range(views):
        tilt, azimuth = 0.52 * np.sqrt(rng.uniform()), rng.uniform(-np.pi, np.pi)
        eye = centre + (0.55 + 0.1 * rng.uniform(-1, 1)) * np.array(
            [np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), -np.cos(tilt)])
        z = (centre - eye) / np.linalg.norm(centre - eye)
        x = np.cross(z, [0, 1, 0])
        x /= np.linalg.norm(x)
        r = np.column_stack([x, np.cross(z, x), z]) @ rotation([0, 0, 1], 0.6 * rng.uniform(-1, 1))
        target_from_camera = transform(r, eye)
        poses.append(np.linalg.inv(TARGET_FROM_BASE) @ target_from_camera @ np.linalg.inv(HAND_FROM_CAMERA))
        c = (np.linalg.inv(target_from_camera) @ np.column_stack([board, np.ones(len(board))]).T)[:3].T
        xy = c[:, :2] / c[:, 2:]
        r2 = (xy ** 2).sum(axis=1, keepdims=True)
        xy = xy * (1 + DIST[0] * r2 + DIST[1] * r2 ** 2)
        uv = xy * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]] + rng.normal(0, noise_px, xy.shape)
        object_points.append(board.copy())
        image_points.append(uv)
    return object_points, image_points, poses


def test_import_and_version():
    assert activecal.__version__.count(".") == 2
    assert activecal.Error.__mro__[1] is RuntimeError


def numbers(node, path=""):
    """Every number of a result document, by its path (timings left out)."""
    if isinstance(node, dict):
        for k, v in node.items():
            if "seconds" not in k:
                yield from numbers(v, path + "." + k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from numbers(v, "%s[%d]" % (path, i))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path, float(node)


def test_calibrate_from_arrays_equals_the_program():
    """28 views from arrays: activecal.calibrate and activecal_calibrate on the dataset written from
    the same arrays agree to 1e-12 in every number of the result."""
    obj, img, poses = chessboard_views(28, 0.3, seed=11)
    dataset = activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024))
    assert dataset.num_views == 28 and dataset.num_points == 54
    result = activecal.calibrate(dataset)
    with tempfile.TemporaryDirectory() as tmp:
        activecal.write_dataset(dataset, os.path.join(tmp, "data"))
        out = os.path.join(tmp, "result.json")
        run = subprocess.run([os.path.join(BIN, "activecal_calibrate"), "--dataset=" + os.path.join(tmp, "data"),
                              "--out=" + out], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        with open(out) as f:
            program = json.load(f)
    ours = result.document
    compared = 0
    for section in ("closed_form", "refined"):
        theirs = dict(numbers(program[section]))
        mine = dict(numbers(ours[section]))
        assert theirs.keys() == mine.keys(), section
        for key, value in theirs.items():
            assert mine[key] == pytest.approx(value, rel=1e-12, abs=1e-12), section + key
            compared += 1
    assert compared > 100
    # The answer itself: the truth within its sigmas.
    error_mm = 1e3 * (result.hand_from_camera[:3, 3] - HAND_FROM_CAMERA[:3, 3])
    assert np.all(np.abs(error_mm) < 4 * result.hand_eye_translation_sigma_mm)


def test_calibrate_hand_eye_in_opencvs_order():
    obj, img, poses = chessboard_views(14, 0.2, seed=12)
    R = [p[:3, :3] for p in poses]
    t = [p[:3, 3].reshape(3, 1) for p in poses]
    # image points as cv2.findChessboardCorners gives them, (n, 1, 2) float32
    img32 = [p.reshape(-1, 1, 2).astype(np.float32) for p in img]
    R_cam2gripper, t_cam2gripper, result = activecal.calibrate_hand_eye(obj, img32, R, t, (1280, 1024),
                                                                        camera_matrix=K, dist_coeffs=np.zeros(5))
    assert R_cam2gripper.shape == (3, 3) and t_cam2gripper.shape == (3, 1)
    assert np.linalg.norm(t_cam2gripper.ravel() - HAND_FROM_CAMERA[:3, 3]) < 2e-3
    angle = np.arccos(np.clip((np.trace(R_cam2gripper.T @ HAND_FROM_CAMERA[:3, :3]) - 1) / 2, -1, 1))
    assert np.degrees(angle) < 0.2
    assert result.camera_matrix.shape == (3, 3) and result.dist_coeffs.shape == (5,)
    assert result.verdict in ("good", "check")
    # The uncertainty as a dict, as the result file's refined.uncertainty.
    u = result.uncertainty
    assert "hand_from_camera" in u and "noise" in u
    # Rotation vectors, as cv2.Rodrigues gives them, read the same.
    rvecs = []
    for r in R:
        angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
        axis = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / (2 * np.sin(angle))
        rvecs.append(axis * angle)
    R2, t2, _ = activecal.calibrate_hand_eye(obj, img32, rvecs, t, (1280, 1024), camera_matrix=K,
                                             dist_coeffs=np.zeros(5))
    assert np.allclose(R2, R_cam2gripper, atol=1e-9) and np.allclose(t2, t_cam2gripper, atol=1e-9)


def test_mistakes_raise_naming_the_field():
    obj, img, poses = chessboard_views(8, 0.2, seed=13)
    with pytest.raises(activecal.Error) as e:
        activecal.make_dataset(obj, [p[:-1] for p in img], base_from_hand=poses, image_size=(1280, 1024))
    assert e.value.code == 1 and "views[0].image_points" in str(e.value)
    with pytest.raises(ValueError, match="image_points"):
        activecal.make_dataset(obj, [p[:, :1] for p in img], base_from_hand=poses, image_size=(1280, 1024))
    with pytest.raises(ValueError, match="camera_matrix"):
        activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024),
                               camera_matrix=np.array([[1400.0, 2.0, 640], [0, 1400, 512], [0, 0, 1]]))
    with pytest.raises(ValueError, match="images"):
        activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024), images=["a.png"])
    with pytest.raises(ValueError, match="base_from_hand"):
        activecal.make_dataset(obj, img, base_from_hand=[p.reshape(16) for p in poses], image_size=(1280, 1024))
    # Tuples and OpenCV's (1, n, 3) / (n, 1, 2) layouts read as the plain ones.
    dataset = activecal.make_dataset(tuple(o.reshape(1, -1, 3) for o in obj), tuple(img),
                                     base_from_hand=tuple(poses), image_size=(1280, 1024))
    assert dataset.num_views == 8 and dataset.num_points == 54
    with pytest.raises(TypeError, match="jackknife"):
        activecal.calibrate(dataset, jackknife=1)
    with pytest.raises(TypeError, match="sigma_px"):
        activecal.calibrate(dataset, sigma_px=True)
    with pytest.raises(TypeError, match="sigma_pixels"):
        activecal.calibrate(dataset, sigma_pixels=0.3)
    with pytest.raises(activecal.Error, match="loss"):
        activecal.calibrate(dataset, loss="l1")
    # Inverted poses: refused with the programs' exit code 4, naming the reading that fits.
    inverted = activecal.make_dataset(obj, img, base_from_hand=[np.linalg.inv(p) for p in poses],
                                      image_size=(1280, 1024))
    with pytest.raises(activecal.Error) as e:
        activecal.calibrate(inverted)
    assert e.value.code == 4 and "invert" in str(e.value)


def test_the_gil_is_released_while_solving():
    obj, img, poses = chessboard_views(20, 0.3, seed=14)
    dataset = activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024))
    done = threading.Event()
    ticks = []

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    activecal.calibrate(dataset, threads=1)
    elapsed = time.monotonic() - start
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < start + elapsed]
    # A thread that waits for the GIL ticks once at most; this one ticks every 5 ms.
    assert len(during) > min(5, elapsed / 0.02), (len(during), elapsed)


def test_numpy_bools_are_bools():
    obj, img, poses = chessboard_views(10, 0.3, seed=16)
    dataset = activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024))
    result = activecal.calibrate(dataset, jackknife=np.bool_(False), search=np.bool_(False))
    assert result.uncertainty["resampling"]["computed"] is False
    assert activecal.calibrate(dataset).uncertainty["resampling"]["computed"] is True


def test_write_and_report():
    obj, img, poses = chessboard_views(10, 0.3, seed=15)
    result = activecal.calibrate(activecal.make_dataset(obj, img, base_from_hand=poses, image_size=(1280, 1024)))
    with tempfile.TemporaryDirectory() as tmp:
        result.write(os.path.join(tmp, "result.yaml"))
        for f in ("result.yaml", "result_camera.yml", "result_exports.yaml", "result_exports.urdf",
                  "result_caminfo.yaml", "result_handeye.yaml"):
            assert os.path.isfile(os.path.join(tmp, f)), f
        result.write_report(os.path.join(tmp, "report"))
        assert os.path.isfile(os.path.join(tmp, "report", "report.html"))
