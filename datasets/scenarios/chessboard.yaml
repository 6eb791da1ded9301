# chessboard: colour-ToF calibration. The robot stands still; a chessboard (5 x 4 inner corners,
# 8 cm squares, 4 cm white margin: 0.56 m x 0.48 m) is held at 18 distinct poses 1.05-1.35 m in
# front of the cameras, each held still for 0.6 s (period 1 s), so that both the 64x48 amplitude
# image and the colour image see the whole board (for cv::calibrateCamera / stereoCalibrate).
# The board turns up to 36 deg about its vertical axis and tilts up to 33 deg (as a calibration
# protocol asks: with tilts of only ~18 deg the principal points and the focal lengths are
# weakly determined, and the extrinsic rotation absorbs their errors).
# The board frame: origin at the board's top-left outer corner, x right, y down, z into the board;
# inner corner (i, j) is at (margin + (i + 1) * square, margin + (j + 1) * square, 0), row-major.
# run.yaml holds a rough nominal T_cam_rgb; truth.yaml the real one.
name: chessboard
world:
  world_seed: 3
  materials:
    wall: {texture: noise, color: [0.55, 0.55, 0.52], color_b: [0.45, 0.45, 0.42], scale_m: 0.5}
    floor: {texture: tiles, color: [0.5, 0.48, 0.44], color_b: [0.3, 0.3, 0.28], scale_m: 0.4}
  objects:
    - {type: horizontal, min_m: [-1, -3], max_m: [4, 3], z_m: 0.0, material: floor}
    - {type: wall, from_m: [4, 3], to_m: [4, -3], z_m: [0, 2.5], material: wall}
  chessboard:
    inner_corners: [5, 4]
    square_m: 0.08
    margin_m: 0.04
    period_s: 1.0
    hold_s: 0.6
    poses:
      - {center_m: [1.421, -0.079, 0.988], facing_deg: 152.6, tilt_deg: -31.1, roll_deg: -3.0}
      - {center_m: [1.625, 0.060, 1.032], facing_deg: 158.0, tilt_deg: 2.7, roll_deg: -6.7}
      - {center_m: [1.402, -0.079, 0.966], facing_deg: 213.8, tilt_deg: 23.8, roll_deg: 9.2}
      - {center_m: [1.590, -0.061, 0.977], facing_deg: 190.1, tilt_deg: 16.7, roll_deg: 10.6}
      - {center_m: [1.614, -0.083, 1.013], facing_deg: 193.7, tilt_deg: 0.4, roll_deg: -9.7}
      - {center_m: [1.492, -0.082, 1.052], facing_deg: 209.0, tilt_deg: 3.4, roll_deg: -6.0}
      - {center_m: [1.623, 0.014, 1.046], facing_deg: 207.5, tilt_deg: 0.5, roll_deg: -2.6}
      - {center_m: [1.530, -0.014, 0.959], facing_deg: 164.5, tilt_deg: 22.5, roll_deg: -13.7}
      - {center_m: [1.364, 0.025, 0.974], facing_deg: 182.7, tilt_deg: -2.2, roll_deg: -4.7}
      - {center_m: [1.649, -0.061, 0.990], facing_deg: 156.4, tilt_deg: 9.5, roll_deg: -6.7}
      - {center_m: [1.457, 0.049, 0.978], facing_deg: 184.7, tilt_deg: 29.2, roll_deg: -12.0}
      - {center_m: [1.368, -0.054, 1.032], facing_deg: 189.2, tilt_deg: -18.9, roll_deg: -5.1}
      - {center_m: [1.403, -0.008, 0.945], facing_deg: 195.7, tilt_deg: 28.4, roll_deg: 13.6}
      - {center_m: [1.570, 0.092, 0.942], facing_deg: 163.3, tilt_deg: 33.5, roll_deg: 8.3}
      - {center_m: [1.473, 0.089, 1.014], facing_deg: 205.2, tilt_deg: -14.9, roll_deg: -9.3}
      - {center_m: [1.483, -0.073, 0.986], facing_deg: 216.5, tilt_deg: -12.1, roll_deg: -14.7}
      - {center_m: [1.363, -0.066, 1.034], facing_deg: 169.2, tilt_deg: -15.1, roll_deg: -12.1}
      - {center_m: [1.645, -0.015, 0.965], facing_deg: 145.1, tilt_deg: -32.0, roll_deg: -9.9}
path:
  waypoints_m: [[0, 0]]
  yaw_deg: 0
  start_hold_s: 0.0
  end_hold_s: 18.0
robot:
  model: ackermann
  ticks_per_revolution: 4096
  nominal: {left_wheel_radius_m: 0.15, right_wheel_radius_m: 0.15, track_width_m: 0.56, wheelbase_m: 0.95}
tof: {width_px: 64, height_px: 48, hfov_deg: 40, rate_hz: 20, amplitude_threshold: 20}
rgb: {enabled: true, width_px: 640, height_px: 480, hfov_deg: 60, rate_hz: 10}
mount:
  T_base_cam: {xyz_m: [0.3, 0.0, 1.0], look_yaw_deg: 0, pitch_down_deg: 0, roll_deg: 0}
  T_cam_rgb: {xyz_m: [0.01432, 0.06397, 0.07084], rpy_deg: [0.05058, 0.07940, -0.01120]}
  # A rough nominal guess (ruler and eye).
  T_cam_rgb_nominal: {xyz_m: [0.0, 0.06, 0.06], rpy_deg: [0, 0, 0]}
