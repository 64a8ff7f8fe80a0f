# A fixed arm, eye-in-hand: a camera on the hand of the near scene's 5-joint
# arm looking down at a 9 x 6 chessboard (30 mm squares, its inner corners as
# points) on the floor half a metre in front of the base. One spatial station
# (the arm's base in the world: Tabb's robot-world X), 24 postures. Used for
# the uncertainty's Monte Carlo coverage on a fixed arm (docs/uncertainty.md).
#
# World frame: floor z = 0, the board near x = 0.45 m; the landmark's z goes
# into the floor, so the camera sees it from above.
format: activecal-scenario/1
name: fixed_arm
camera:
  image_size: [640, 480]
  pixel_pitch: [9.9e-6, 9.9e-6]
  focal_length: 0.006
  scale_x: 1.0
  principal_point: [320, 240]
  distortion: [0, 0]
landmark:
  world_from_landmark:          # landmark x = world x, y = -world y, z = down
    rotation: [[1, 0, 0], [0, -1, 0], [0, 0, -1]]
    translation: [0.45, 0.0, 0.0]
  points: [
    [-0.12, -0.07, 0.0], [-0.09, -0.07, 0.0], [-0.06, -0.07, 0.0], [-0.03, -0.07, 0.0], [0.00, -0.07, 0.0], [0.03, -0.07, 0.0], [0.06, -0.07, 0.0], [0.09, -0.07, 0.0], [0.12, -0.07, 0.0],
    [-0.12, -0.04, 0.0], [-0.09, -0.04, 0.0], [-0.06, -0.04, 0.0], [-0.03, -0.04, 0.0], [0.00, -0.04, 0.0], [0.03, -0.04, 0.0], [0.06, -0.04, 0.0], [0.09, -0.04, 0.0], [0.12, -0.04, 0.0],
    [-0.12, -0.01, 0.0], [-0.09, -0.01, 0.0], [-0.06, -0.01, 0.0], [-0.03, -0.01, 0.0], [0.00, -0.01, 0.0], [0.03, -0.01, 0.0], [0.06, -0.01, 0.0], [0.09, -0.01, 0.0], [0.12, -0.01, 0.0],
    [-0.12, 0.01, 0.0], [-0.09, 0.01, 0.0], [-0.06, 0.01, 0.0], [-0.03, 0.01, 0.0], [0.00, 0.01, 0.0], [0.03, 0.01, 0.0], [0.06, 0.01, 0.0], [0.09, 0.01, 0.0], [0.12, 0.01, 0.0],
    [-0.12, 0.04, 0.0], [-0.09, 0.04, 0.0], [-0.06, 0.04, 0.0], [-0.03, 0.04, 0.0], [0.00, 0.04, 0.0], [0.03, 0.04, 0.0], [0.06, 0.04, 0.0], [0.09, 0.04, 0.0], [0.12, 0.04, 0.0],
    [-0.12, 0.07, 0.0], [-0.09, 0.07, 0.0], [-0.06, 0.07, 0.0], [-0.03, 0.07, 0.0], [0.00, 0.07, 0.0], [0.03, 0.07, 0.0], [0.06, 0.07, 0.0], [0.09, 0.07, 0.0], [0.12, 0.07, 0.0]]
robot:
  base: spatial
  base_from_arm: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0.0, 0.0, 0.10]}
  arm_dh:                       # standard DH: Rz(q + theta_offset) Tz(d) Tx(a) Rx(alpha)
    - {a: 0.0,  alpha: 1.5707963267948966, d: 0.35, theta_offset: 0.0, limits: [-3.14, 3.14]}
    - {a: 0.30, alpha: 0.0, d: 0.0, theta_offset: 0.0, limits: [-0.3, 2.2]}
    - {a: 0.25, alpha: 0.0, d: 0.0, theta_offset: 0.0, limits: [-2.4, 2.4]}
    - {a: 0.0,  alpha: 1.5707963267948966, d: 0.0, theta_offset: 1.5707963267948966, limits: [-2.0, 2.0]}
    - {a: 0.0,  alpha: 0.0, d: 0.12, theta_offset: 0.0, limits: [-3.14, 3.14]}
  hand_from_camera:             # the truth: camera x along hand y, 4 cm off the flange
    rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    translation: [0.0, 0.04, 0.03]
stations:                       # true world_from_base: the arm bolted near the origin
  - {rotation: [[0.9998468750, -0.0174991068, 0], [0.0174991068, 0.9998468750, 0], [0, 0, 1]], translation: [0.02, -0.01, 0.0]}
postures_per_station: 24
simulation:
  noise_px: 0.3
  outlier_rate: 0.0
  features: [points]
  aim_jitter_rad: 0.08
  border_px: 10
  min_extent_px: 8
nominal:
  focal_error: 0.02
  center_error_px: 3
  hand_eye_rotation_rad: 0.02
  hand_eye_translation_m: 0.005
  odometry_sigma_xy_m: 0.02
  odometry_sigma_theta_rad: 0.01
