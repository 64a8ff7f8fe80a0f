format: activecal-ground-truth/1
camera:
  focal_length: 0.008
  scale_x: 1
  principal_point: [320, 240]
  distortion: [0, 0]
hand_from_camera:
  rotation:
    - [2.220446049250313e-16, -1, 0]
    - [1, 2.220446049250313e-16, 0]
    - [0, 0, 1]
  translation: [0, 0.04, 0.03]
stations:
  - [-0.8, 2, -1.5]
  - [0.9, 2.6, -1.7]
  - [0, 3.2, -1.4]
  - [-1.2, 3.8, -1.6]
