# generate.mjs's scene
hand_from_camera: {translation: [0.03, -0.05, 0.08], quaternion_xyzw: [0.03534060950936696, 0.03534060950936696, 0.7062230818371107, 0.7062230818371108]}
camera: {width: 320, height: 240, f: 330, cx: 159.5, cy: 119.5}
target: {type: chessboard, rows: 6, cols: 9, square: 0.02}
frames: 8 postures, 53 images
