# calibration_floor: the robot-camera calibration manoeuvre. The camera looks forward and down at
# a tiled floor and a fixed box ahead while the robot drives 4 m straight at zero steering.
# run.yaml has only a rough guess of T_base_cam (rotation off by several degrees); truth.yaml
# has the real mount.
name: calibration_floor
world:
  world_seed: 5
  materials:
    floor: {texture: tiles, color: [0.6, 0.58, 0.52], color_b: [0.32, 0.3, 0.28], scale_m: 0.3}
    wall: {texture: noise, color: [0.84, 0.82, 0.77], color_b: [0.66, 0.64, 0.6], scale_m: 0.4}
    crate: {texture: noise, color: [0.72, 0.58, 0.38], color_b: [0.58, 0.45, 0.28], scale_m: 0.1}
  objects:
    - {type: horizontal, min_m: [-3, -4], max_m: [12, 4], z_m: 0.0, material: floor}
    - {type: wall, from_m: [12, -4], to_m: [12, 4], z_m: [0, 2.5], material: wall}
    - {type: wall, from_m: [-3, 4], to_m: [-3, -4], z_m: [0, 2.5], material: wall}
    - {type: wall, from_m: [-3, -4], to_m: [12, -4], z_m: [0, 2.5], material: wall}
    - {type: wall, from_m: [12, 4], to_m: [-3, 4], z_m: [0, 2.5], material: wall}
    - {type: box, min_m: [7.5, -0.4, 0], max_m: [8.1, 0.4, 0.8], material: crate}
  tags:
    - {id: 30, size_m: 0.16, center_m: [7.5, 0.0, 0.55], facing_deg: 180}
path:
  waypoints_m: [[0, 0], [4, 0]]
  closed: false
  speed_mps: 0.4
  accel_mps2: 0.3
  start_hold_s: 1.0
  end_hold_s: 1.0
robot:
  model: ackermann
  ticks_per_revolution: 4096
  rate_hz: 100
  steering_noise_rad: 0.002
  steering_bias_rad: 0.005
  slip_noise_m_per_sqrt_m: 0.001
  nominal: {left_wheel_radius_m: 0.15, right_wheel_radius_m: 0.15, track_width_m: 0.56, wheelbase_m: 0.95}
  true: {left_wheel_radius_m: 0.1522, right_wheel_radius_m: 0.1527, track_width_m: 0.567, wheelbase_m: 0.95}
tof: {width_px: 64, height_px: 48, hfov_deg: 40, rate_hz: 20, amplitude_threshold: 20}
rgb: {enabled: true, width_px: 640, height_px: 480, hfov_deg: 60, rate_hz: 10}
mount:
  T_base_cam: {xyz_m: [0.45, 0.05, 0.8], look_yaw_deg: 2.0, pitch_down_deg: 24.0, roll_deg: 1.5}
  # A rough guess, as measured with a tape and a protractor.
  T_base_cam_nominal: {xyz_m: [0.42, 0.0, 0.78], look_yaw_deg: 0.0, pitch_down_deg: 20.0, roll_deg: 0.0}
  T_cam_rgb: {xyz_m: [0.01432, 0.06397, 0.07084], rpy_deg: [0.05058, 0.07940, -0.01120]}
