# The paper's experiment (Jin, Park and Lee, Table 1): the IRL-2001 landmark,
# a 0.10 m black square beside a 0.05 m black square on white, on a corridor
# wall; a mobile base with a 5-joint arm and a hand camera visits six stations
# 5-8 m from the landmark and takes several postures at each.
#
# World frame: floor z = 0, the wall is the plane y = 0, the corridor is y > 0.
format: activecal-scenario/1
name: corridor
camera:                         # the true camera
  image_size: [640, 480]
  pixel_pitch: [9.9e-6, 9.9e-6]
  focal_length: 0.016
  scale_x: 1.0
  principal_point: [320, 240]
  distortion: [0, 0]
landmark:
  preset: irl2001               # points 0-7, segments 0-7 (see datasets/FORMAT.md)
  # landmark x = -world x (right as seen from the corridor), y = down, z = into the wall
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
stations:                       # true [x, y, theta] of the base, 5-8 m from the landmark
  - [-1.0, 5.75, -1.50]
  - [1.2, 6.0, -1.70]
  - [0.3, 6.5, -1.40]
  - [-1.8, 6.8, -1.60]
  - [1.5, 7.3, -1.55]
  - [-0.6, 7.7, -1.65]
postures_per_station: 6
simulation:
  noise_px: 0.3
  outlier_rate: 0.0
  features: [points, segments]
  aim_jitter_rad: 0.15       # the landmark anywhere in the central field of view
  border_px: 10
  min_extent_px: 8
nominal:                        # how far the dataset's starting guesses are from the truth
  focal_error: 0.02
  center_error_px: 3
  hand_eye_rotation_rad: 0.02
  hand_eye_translation_m: 0.005
  odometry_sigma_xy_m: 0.10
  odometry_sigma_theta_rad: 0.03
