# Round objects for the conic estimators (cylinders' rims and balls): a disc
# on the wall, a horizontal ring, a ball, and four reference points.
#
# World frame: floor z = 0, the wall is the plane y = 0, the corridor is y > 0.
format: activecal-scenario/1
name: round
camera:                         # the true camera
  image_size: [640, 480]
  pixel_pitch: [9.9e-6, 9.9e-6]
  focal_length: 0.008
  scale_x: 1.0
  principal_point: [320, 240]
  distortion: [0, 0]
landmark:
  # round objects (paper section 5): a disc on the wall, a horizontal ring and a ball
  circles:
    - {center: [0.0, 0.0, 0.0], normal: [0, 0, -1], radius: 0.10}
    - {center: [0.3, 0.25, -0.2], normal: [0, 1, 0], radius: 0.08}
  spheres:
    - {center: [-0.3, 0.1, -0.15], radius: 0.06}
  points: [[0.3, 0.25, 0], [-0.3, 0.25, 0], [0.3, -0.1, 0], [-0.3, -0.1, 0]]
  world_from_landmark:
    rotation: [[-1, 0, 0], [0, 0, -1], [0, -1, 0]]
    translation: [0.10, 0.0, 1.30]
robot:
  base: planar
  base_from_arm: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], translation: [0.10, 0.0, 0.40]}
  arm_dh:                       # standard DH: Rz(q + theta_offset) Tz(d) Tx(a) Rx(alpha)
    - {a: 0.0,  alpha: 1.5707963267948966, d: 0.35, theta_offset: 0.0, limits: [-3.14, 3.14]}
    - {a: 0.30, alpha: 0.0, d: 0.0, theta_offset: 0.0, limits: [-0.3, 2.2]}
    - {a: 0.25, alpha: 0.0, d: 0.0, theta_offset: 0.0, limits: [-2.4, 2.4]}
    - {a: 0.0,  alpha: 1.5707963267948966, d: 0.0, theta_offset: 1.5707963267948966, limits: [-2.0, 2.0]}
    - {a: 0.0,  alpha: 0.0, d: 0.12, theta_offset: 0.0, limits: [-3.14, 3.14]}
  hand_from_camera:             # the truth: camera x along hand y, 4 cm off the flange
    rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    translation: [0.0, 0.04, 0.03]
stations:                       # true [x, y, theta], 2-4 m from the landmark
  - [-0.8, 2.0, -1.50]
  - [0.9, 2.6, -1.70]
  - [0.0, 3.2, -1.40]
  - [-1.2, 3.8, -1.60]
postures_per_station: 6
simulation:
  noise_px: 0.3
  outlier_rate: 0.0
  features: [points, conics]
  aim_jitter_rad: 0.05
  border_px: 10
  min_extent_px: 8
nominal:                        # how far the dataset's starting guesses are from the truth
  focal_error: 0.02
  center_error_px: 3
  hand_eye_rotation_rad: 0.02
  hand_eye_translation_m: 0.005
  odometry_sigma_xy_m: 0.10
  odometry_sigma_theta_rad: 0.03
