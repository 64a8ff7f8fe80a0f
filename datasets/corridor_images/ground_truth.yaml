format: activecal-ground-truth/1
camera:
  focal_length: 0.016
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
  - [-1, 5.75, -1.5]
  - [1.2, 6, -1.7]
  - [0.3, 6.5, -1.4]
  - [-1.8, 6.8, -1.6]
  - [1.5, 7.3, -1.55]
  - [-0.6, 7.7, -1.65]
