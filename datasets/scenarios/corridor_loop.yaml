# corridor_loop: the original experiment (Bernshausen et al. 2011). A closed rectangular corridor
# loop, 25 m x 20 m outside, 2 m wide, 2.5 m high, driven once counter-clockwise at 0.8 m/s. The
# ToF camera looks at the LEFT wall (the inner block's wall, ~0.75 m away), as in the paper,
# because of its narrow field of view. tag36h11 tags every 5-8 m at camera height (1.0 m).
# Three long stretches of flat wall (south x 7..15, east y 12..18, west y 9..18) are geometrically
# featureless on purpose: ICP is degenerate along the wall there. Elsewhere: door recesses,
# pillars and boxes.
name: corridor_loop
world:
  world_seed: 11
  materials:
    plain: {texture: plain, color: [0.82, 0.81, 0.78], nir_reflectivity: 0.75}
    plaster: {texture: noise, color: [0.85, 0.83, 0.78], color_b: [0.62, 0.6, 0.56], scale_m: 0.35}
    poster: {texture: poster, color: [0.8, 0.8, 0.74]}
    bricks: {texture: bricks, color: [0.62, 0.3, 0.22], color_b: [0.78, 0.76, 0.72], scale_m: 0.12}
    stripes: {texture: stripes, color: [0.75, 0.78, 0.85], color_b: [0.45, 0.52, 0.68], scale_m: 0.3}
    door: {texture: noise, color: [0.55, 0.38, 0.22], color_b: [0.42, 0.28, 0.15], scale_m: 0.08}
    metal: {texture: noise, color: [0.5, 0.52, 0.55], color_b: [0.35, 0.36, 0.4], scale_m: 0.05}
    cardboard: {texture: noise, color: [0.72, 0.58, 0.38], color_b: [0.6, 0.46, 0.3], scale_m: 0.1}
    floor: {texture: tiles, color: [0.55, 0.55, 0.52], color_b: [0.3, 0.3, 0.3], scale_m: 0.5}
    ceiling: {texture: tiles, color: [0.9, 0.9, 0.88], color_b: [0.7, 0.7, 0.7], scale_m: 0.625}
  objects:
    - {type: horizontal, min_m: [0, 0], max_m: [25, 20], z_m: 0.0, material: floor}
    - {type: horizontal, min_m: [0, 0], max_m: [25, 20], z_m: 2.5, material: ceiling}
    # Outer walls (front side faces into the corridor: listed counter-clockwise).
    - {type: wall, from_m: [0, 0], to_m: [25, 0], z_m: [0, 2.5], material: plaster}
    - {type: wall, from_m: [25, 0], to_m: [25, 20], z_m: [0, 2.5], material: plaster}
    - {type: wall, from_m: [25, 20], to_m: [0, 20], z_m: [0, 2.5], material: plaster}
    - {type: wall, from_m: [0, 20], to_m: [0, 0], z_m: [0, 2.5], material: plaster}
    # Inner block x 2..23, y 2..18 (listed clockwise so the front faces the corridor).
    # South inner wall (y = 2), seen while driving +x.
    - type: wall
      from_m: [23, 2]
      to_m: [15, 2]
      z_m: [0, 2.5]
      material: poster
      openings: [{at_m: 4.0, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - {type: wall, from_m: [15, 2], to_m: [7, 2], z_m: [0, 2.5], material: plain}
    - type: wall
      from_m: [7, 2]
      to_m: [2, 2]
      z_m: [0, 2.5]
      material: bricks
      openings: [{at_m: 0.6, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - {type: box, min_m: [20.0, 1.8, 0], max_m: [20.3, 2.0, 2.5], material: plaster}
    - {type: box, min_m: [3.0, 1.6, 0], max_m: [4.0, 2.0, 1.05], material: cardboard}
    # East inner wall (x = 23), seen while driving +y.
    - {type: wall, from_m: [23, 18], to_m: [23, 12], z_m: [0, 2.5], material: plain}
    - type: wall
      from_m: [23, 12]
      to_m: [23, 2]
      z_m: [0, 2.5]
      material: plaster
      openings: [{at_m: 4.1, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - {type: box, min_m: [22.6, 9.0, 0], max_m: [23.0, 10.0, 1.05], material: metal}
    - {type: box, min_m: [22.8, 3.5, 0], max_m: [23.0, 3.8, 2.5], material: plaster}
    # North inner wall (y = 18), seen while driving -x.
    - type: wall
      from_m: [2, 18]
      to_m: [12, 18]
      z_m: [0, 2.5]
      material: bricks
      openings: [{at_m: 7.0, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - type: wall
      from_m: [12, 18]
      to_m: [23, 18]
      z_m: [0, 2.5]
      material: poster
      openings: [{at_m: 3.5, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - {type: box, min_m: [21.0, 18.0, 0], max_m: [22.0, 18.4, 1.05], material: cardboard}
    - {type: box, min_m: [7.0, 18.0, 0], max_m: [7.3, 18.2, 2.5], material: plaster}
    # West inner wall (x = 2), seen while driving -y.
    - type: wall
      from_m: [2, 2]
      to_m: [2, 9]
      z_m: [0, 2.5]
      material: stripes
      openings: [{at_m: 3.0, width_m: 0.9, height_m: 2.05, depth_m: 0.2, material: door}]
    - {type: wall, from_m: [2, 9], to_m: [2, 18], z_m: [0, 2.5], material: plain}
    - {type: box, min_m: [2.0, 6.5, 0], max_m: [2.4, 7.3, 1.05], material: metal}
  # Tags: center_m on the wall surface, facing_deg = direction the printed side faces.
  tags:
    - {id: 0, size_m: 0.16, center_m: [16.0, 2.0, 1.0], facing_deg: -90}
    - {id: 1, size_m: 0.16, center_m: [22.0, 2.0, 1.0], facing_deg: -90}
    - {id: 2, size_m: 0.16, center_m: [23.0, 5.0, 1.0], facing_deg: 0}
    - {id: 3, size_m: 0.16, center_m: [23.0, 11.5, 1.0], facing_deg: 0}
    - {id: 4, size_m: 0.16, center_m: [23.0, 17.0, 1.0], facing_deg: 0}
    - {id: 5, size_m: 0.16, center_m: [19.0, 18.0, 1.0], facing_deg: 90}
    - {id: 6, size_m: 0.16, center_m: [12.5, 18.0, 1.0], facing_deg: 90}
    - {id: 7, size_m: 0.16, center_m: [5.0, 18.0, 1.0], facing_deg: 90}
    - {id: 8, size_m: 0.16, center_m: [2.0, 14.0, 1.0], facing_deg: 180}
    - {id: 9, size_m: 0.16, center_m: [2.0, 8.0, 1.0], facing_deg: 180}
    - {id: 10, size_m: 0.16, center_m: [2.0, 3.0, 1.0], facing_deg: 180}
    - {id: 11, size_m: 0.16, center_m: [4.5, 2.0, 1.0], facing_deg: -90}
    - {id: 12, size_m: 0.16, center_m: [10.0, 2.0, 1.0], facing_deg: -90}
path:
  # Centre line of the corridor, counter-clockwise; corners are arcs of 1 m radius around the
  # inner block's corners, so the camera keeps its distance to the wall through the turns.
  waypoints_m: [[1, 1], [24, 1], [24, 19], [1, 19]]
  closed: true
  corner_radius_m: 1.0
  speed_mps: 0.8
  accel_mps2: 0.4
  start_hold_s: 0.5
  end_hold_s: 0.5
robot:
  # The original robot is an electric scooter: steered front wheels, encoders on the rear wheels.
  model: ackermann
  ticks_per_revolution: 4096
  rate_hz: 100
  noise_fraction: 0.02
  steering_noise_rad: 0.006
  steering_bias_rad: 0.005
  slip_noise_m_per_sqrt_m: 0.001
  nominal: {left_wheel_radius_m: 0.15, right_wheel_radius_m: 0.15, track_width_m: 0.56, wheelbase_m: 0.95}
  true: {left_wheel_radius_m: 0.1522, right_wheel_radius_m: 0.1527, track_width_m: 0.567, wheelbase_m: 0.95}
tof:
  width_px: 64
  height_px: 48
  hfov_deg: 40
  rate_hz: 20
  modulation_frequency_hz: 20.0e6
  amplitude_threshold: 20
  min_range_m: 0.1
  max_range_m: 7.5
rgb: {enabled: true, width_px: 640, height_px: 480, hfov_deg: 60, rate_hz: 10}
mount:
  # ToF camera on the left side of the scooter, 1 m high, looking left, tilted 2 degrees down.
  T_base_cam: {xyz_m: [0.35, 0.25, 1.0], look_yaw_deg: 90, pitch_down_deg: 2.0, roll_deg: 0}
  # What run.yaml says: about as good as the robot-camera calibration recovers
  # (calibrate_robot_camera: 0.004 deg on calibration_floor; here about 0.04 deg, 2 mm).
  T_base_cam_nominal: {xyz_m: [0.352, 0.248, 1.002], look_yaw_deg: 90.03, pitch_down_deg: 1.97, roll_deg: 0.02}
  # Colour camera in the ToF frame: the paper's measured offset (mm and degrees).
  T_cam_rgb: {xyz_m: [0.01432, 0.06397, 0.07084], rpy_deg: [0.05058, 0.07940, -0.01120]}
landmarks: {survey_noise_m: 0.0, survey_noise_deg: 0.0}
faults: {}
