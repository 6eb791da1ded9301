name: corridor
groundtruth_frame: base
tof:
  intrinsics: {width_px: 64, height_px: 48, fx_px: 50.8, fy_px: 50.8, cx_px: 31.5, cy_px: 23.5, distortion_k1_k2_p1_p2_k3: [0, 0, 0, 0, 0]}
  modulation_frequency_hz: 20000000
  depth_scale_per_m: 1000
  min_range_m: 0.1
  max_range_m: 7.5
  rate_hz: 20
rgb:
  intrinsics: {width_px: 320, height_px: 240, fx_px: 300, fy_px: 300, cx_px: 159.5, cy_px: 119.5}
  rate_hz: 15
wheels:
  model: differential
  ticks_per_revolution: 1024
  left_wheel_radius_m: 0.1
  right_wheel_radius_m: 0.1
  track_width_m: 0.5
  counter_bits: 16
  max_wheel_speed_mps: 5
T_base_cam: {translation_m: [0.1, 0, 0.3], quaternion_xyzw: [0, 0, 0, 1]}
T_cam_rgb: {translation_m: [0.02, 0, 0], quaternion_xyzw: [0, 0, 0, 1]}
