"""activecal: hand-eye and camera calibration of a robot, with every sigma.

    import activecal
    dataset = activecal.import_folder(images="imgs", poses="poses.txt", setup="eye_in_hand",
                                      target="chessboard", target_rows=6, target_cols=9,
                                      target_square_m=0.025)
    result = activecal.calibrate(dataset)
    result.hand_from_camera              # 4 x 4, m: the camera's optical frame in the flange frame
    result.uncertainty["hand_from_camera"]       # every sigma, as the result file's refined.uncertainty
    result.verdict                       # good, check or unusable

Or from arrays, in OpenCV's order and conventions:

    R, t, result = activecal.calibrate_hand_eye(object_points, image_points,
                                                R_gripper2base, t_gripper2base, image_size)

Every transform is a_from_b (p_a = R p_b + t), metres and radians unless a name says mm, deg or px.
Keyword options are named as activecal_calibrate's and activecal_import's flags. A failure raises
activecal.Error, whose `code` is the programs' exit code (1 bad input, 3 unusable result, 4 the
poses fit only read another way).
"""
import json as _json
import os as _os

from ._activecal import (Dataset, Error, Result, __version__, import_folder, make_dataset,  # noqa: E402
                         read_dataset, write_dataset)
from ._activecal import calibrate as _calibrate  # noqa: E402
from ._activecal import _add_codec_candidate  # noqa: E402

# OpenCV's image codecs are a module of their own (lib/activecal/ when installed, bin/ in a build);
# _paths.py says where it lies from this folder, written at configure time for this install.
try:
    from ._paths import CODEC_MODULE as _codec_module  # noqa: E402
    _add_codec_candidate(_os.path.normpath(_os.path.join(_os.path.dirname(_os.path.abspath(__file__)),
                                                          _codec_module)))
except ImportError:
    pass

import numpy as _np  # noqa: E402

__all__ = ["Dataset", "Error", "Result", "calibrate", "calibrate_hand_eye", "import_folder", "make_dataset",
           "read_dataset", "write_dataset", "__version__"]


def _document(result):
    return _json.loads(result.result_json)


# The result file as a dict, and its uncertainty block (refined.uncertainty: every sigma in mm
# and deg, the noise they hold at, the jackknife's check, the correlations).
Result.document = property(_document, doc="the result file (activecal-result/1) as a dict")
Result.uncertainty = property(lambda r: _document(r)["refined"].get("uncertainty", {}),
                              doc="the result's refined.uncertainty as a dict")


def calibrate(dataset, **options):
    """The closed form, then one refinement, the uncertainty and the checks (activecal_calibrate's job).

    Keyword options are activecal_calibrate's flags: sigma_px (0: measured), free, fix, loss,
    robot_noise, robot_sigma_mm, robot_sigma_deg, jackknife, search, distortion_trial,
    check_conventions, allow_poor_fit, max_iterations, threads, camera_link, ...
    """
    return _calibrate(dataset, **options)


def _matrix4(r, t):
    m = _np.eye(4)
    m[:3, :3] = _np.asarray(r, dtype=float).reshape(3, 3)
    m[:3, 3] = _np.asarray(t, dtype=float).reshape(3)
    return m


def calibrate_hand_eye(object_points, image_points, R_gripper2base, t_gripper2base, image_size,
                       camera_matrix=None, dist_coeffs=None, setup="eye_in_hand", **options):
    """A hand-eye calibration from what OpenCV's users already have.

    object_points, image_points: per view, as for cv2.calibrateCamera ((n, 3) in the target's frame,
    metres; (n, 2) or (n, 1, 2) pixels). R_gripper2base, t_gripper2base: per view, as for
    cv2.calibrateHandEye: the gripper's pose in the robot's base frame as the controller reports it
    (3 x 3 or a rotation vector, and metres). image_size: (width, height). camera_matrix,
    dist_coeffs: an initial guess (optional): the intrinsics are calibrated with the hand-eye.

    setup="eye_to_hand" (the camera fixed, the target on the gripper): pass the gripper's poses as
    reported, not inverted as cv2.calibrateHandEye asks for; the answer is then base_from_camera.

    Returns (R_cam2gripper, t_cam2gripper, result): the camera's pose in the gripper frame
    (eye_to_hand: in the base frame) as cv2.calibrateHandEye returns it, and the full Result
    (intrinsics, stations, sigmas, verdict). Options as for calibrate().
    """
    if len(R_gripper2base) != len(t_gripper2base):
        raise ValueError("R_gripper2base and t_gripper2base: %d and %d views" % (len(R_gripper2base),
                                                                                 len(t_gripper2base)))
    poses = []
    for r, t in zip(R_gripper2base, t_gripper2base):
        r = _np.asarray(r, dtype=float)
        if r.size == 3:  # a rotation vector, as cv2.Rodrigues takes it
            v = r.reshape(3)
            angle = _np.linalg.norm(v)
            k = _np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
            r = _np.eye(3) if angle == 0 else (_np.eye(3) + _np.sin(angle) / angle * k +
                                               (1 - _np.cos(angle)) / angle ** 2 * k @ k)
        poses.append(_matrix4(r, t))
    dataset = make_dataset(list(object_points), list(image_points), base_from_hand=poses,
                           image_size=(int(image_size[0]), int(image_size[1])), setup=setup,
                           camera_matrix=camera_matrix, dist_coeffs=dist_coeffs, name="calibrate_hand_eye")
    result = calibrate(dataset, **options)
    m = result.hand_from_camera
    return m[:3, :3].copy(), m[:3, 3].reshape(3, 1).copy(), result
