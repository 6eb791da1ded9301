# tofslam run description (units in every key; see datasets/README.md)
name: room
groundtruth_frame: base
tof:
  intrinsics:
    width_px: 64
    height_px: 48
    fx_px: 87.9192774225
    fy_px: 87.9192774225
    cx_px: 31.5
    cy_px: 23.5
    distortion_k1_k2_p1_p2_k3: [0, 0, 0, 0, 0]
  modulation_frequency_hz: 20000000
  depth_scale_per_m: 1000
  amplitude_threshold: 20
  min_range_m: 0.1
  max_range_m: 7.5
  rate_hz: 20
rgb:
  intrinsics:
    width_px: 640
    height_px: 480
    fx_px: 554.256258422
    fy_px: 554.256258422
    cx_px: 319.5
    cy_px: 239.5
    distortion_k1_k2_p1_p2_k3: [0, 0, 0, 0, 0]
  rate_hz: 10
wheels:
  model: differential
  ticks_per_revolution: 4096
  left_wheel_radius_m: 0.1
  right_wheel_radius_m: 0.1
  track_width_m: 0.45
  wheelbase_m: 0.9
  rate_hz: 100
  noise_fraction: 0.02
  steering_noise_rad: 0.001
T_base_cam: {translation_m: [0.303, 0.003, 0.898], quaternion_xyzw: [-0.524440183463, 0.519883433154, -0.476387519528, 0.477219699026]}
T_cam_rgb: {translation_m: [0.01432, 0.06397, 0.07084], quaternion_xyzw: [0.000441461367964, 0.000692852445665, -9.80442447863e-05, 0.999999657727]}
