# room: a small furnished room (5 m x 4 m x 2.5 m) with tags on every wall; a differential-drive
# robot with a forward-looking camera drives one rounded loop (~20 s).
name: room
world:
  world_seed: 23
  materials:
    wall: {texture: noise, color: [0.86, 0.84, 0.78], color_b: [0.7, 0.68, 0.62], scale_m: 0.4}
    poster: {texture: poster, color: [0.84, 0.82, 0.76]}
    bricks: {texture: bricks, color: [0.6, 0.32, 0.24], color_b: [0.8, 0.78, 0.74], scale_m: 0.1}
    wood: {texture: stripes, color: [0.6, 0.42, 0.25], color_b: [0.52, 0.35, 0.2], scale_m: 0.06}
    fabric: {texture: noise, color: [0.25, 0.35, 0.55], color_b: [0.18, 0.25, 0.42], scale_m: 0.05}
    metal: {texture: noise, color: [0.55, 0.56, 0.58], color_b: [0.4, 0.41, 0.44], scale_m: 0.05}
    door: {texture: noise, color: [0.5, 0.33, 0.2], color_b: [0.4, 0.26, 0.15], scale_m: 0.08}
    glass: {texture: plain, color: [0.35, 0.45, 0.55], nir_reflectivity: 0.1}
    floor: {texture: tiles, color: [0.62, 0.58, 0.5], color_b: [0.35, 0.33, 0.3], scale_m: 0.4}
    ceiling: {texture: plain, color: [0.92, 0.92, 0.9]}
  objects:
    - {type: horizontal, min_m: [0, 0], max_m: [5, 4], z_m: 0.0, material: floor}
    - {type: horizontal, min_m: [0, 0], max_m: [5, 4], z_m: 2.5, material: ceiling}
    - type: wall
      from_m: [0, 0]
      to_m: [5, 0]
      z_m: [0, 2.5]
      material: poster
      openings: [{at_m: 3.2, width_m: 1.2, height_m: 1.0, sill_m: 0.9, depth_m: 0.25, material: glass}]
    - {type: wall, from_m: [5, 0], to_m: [5, 4], z_m: [0, 2.5], material: bricks}
    - type: wall
      from_m: [5, 4]
      to_m: [0, 4]
      z_m: [0, 2.5]
      material: wall
      openings: [{at_m: 0.6, width_m: 0.9, height_m: 2.05, depth_m: 0.15, material: door}]
    - {type: wall, from_m: [0, 4], to_m: [0, 0], z_m: [0, 2.5], material: poster}
    - {type: box, min_m: [0.0, 2.4, 0], max_m: [0.5, 3.5, 1.8], material: wood}       # cabinet
    - {type: box, min_m: [4.2, 0.2, 0.72], max_m: [4.95, 1.3, 0.77], material: wood}  # table top
    - {type: box, min_m: [4.25, 0.25, 0], max_m: [4.3, 0.3, 0.72], material: metal}
    - {type: box, min_m: [4.85, 1.2, 0], max_m: [4.9, 1.25, 0.72], material: metal}
    - {type: box, min_m: [2.0, 3.55, 0], max_m: [3.8, 4.0, 0.8], material: fabric}    # sofa
    - {type: box, min_m: [0.1, 0.15, 0], max_m: [0.55, 0.6, 0.5], material: metal}    # crate
  tags:
    - {id: 20, size_m: 0.16, center_m: [2.2, 0.0, 0.9], facing_deg: 90}
    - {id: 21, size_m: 0.16, center_m: [5.0, 2.0, 0.9], facing_deg: 180}
    - {id: 22, size_m: 0.16, center_m: [1.2, 4.0, 0.9], facing_deg: -90}
    - {id: 23, size_m: 0.16, center_m: [0.0, 1.5, 0.9], facing_deg: 0}
    - {id: 24, size_m: 0.16, center_m: [5.0, 3.3, 1.2], facing_deg: 180}
    - {id: 25, size_m: 0.16, center_m: [3.0, 4.0, 1.2], facing_deg: -90}
path:
  waypoints_m: [[1.3, 1.1], [3.7, 1.1], [3.7, 2.9], [1.3, 2.9]]
  closed: true
  corner_radius_m: 0.6
  speed_mps: 0.45
  accel_mps2: 0.3
  start_hold_s: 0.5
  end_hold_s: 0.5
robot:
  model: differential
  ticks_per_revolution: 4096
  rate_hz: 100
  noise_fraction: 0.02
  slip_noise_m_per_sqrt_m: 0.001
  nominal: {left_wheel_radius_m: 0.1, right_wheel_radius_m: 0.1, track_width_m: 0.45}
  true: {left_wheel_radius_m: 0.1013, right_wheel_radius_m: 0.1018, track_width_m: 0.455}
tof: {width_px: 64, height_px: 48, hfov_deg: 40, rate_hz: 20, amplitude_threshold: 20}
rgb: {enabled: true, width_px: 640, height_px: 480, hfov_deg: 60, rate_hz: 10}
mount:
  T_base_cam: {xyz_m: [0.3, 0.0, 0.9], look_yaw_deg: 0, pitch_down_deg: 5.0, roll_deg: 0}
  T_base_cam_nominal: {xyz_m: [0.302, 0.002, 0.898], look_yaw_deg: 0.03, pitch_down_deg: 5.02, roll_deg: -0.02}
  T_cam_rgb: {xyz_m: [0.01432, 0.06397, 0.07084], rpy_deg: [0.05058, 0.07940, -0.01120]}
