# tofslam simulator ground truth (true calibration, true tag poses, faults).
# Tag frame as AprilTag's estimate_tag_pose: origin at the centre, x right, y down,
# z into the tag. size_m = edge of the black square.
scenario: room
seed: 1
wheels:
  model: differential
  ticks_per_revolution: 4096
  left_wheel_radius_m: 0.1013
  right_wheel_radius_m: 0.1018
  track_width_m: 0.455
  wheelbase_m: 0.9
  rate_hz: 100
  steering_bias_rad: 0
  slip_noise_m_per_sqrt_m: 0.001
T_base_cam: {translation_m: [0.3, 0, 0.9], quaternion_xyzw: [-0.521333804474, 0.521333804474, -0.477714417108, 0.477714417108]}
T_cam_rgb: {translation_m: [0.01432, 0.06397, 0.07084], quaternion_xyzw: [0.000441461367964, 0.000692852445665, -9.80442447863e-05, 0.999999657727]}
tags:
  - id: 20
    rendered_id: 20
    size_m: 0.16
    T_world_tag: {translation_m: [2.2, 0, 0.9], quaternion_xyzw: [-2.16489014059e-17, -0.707106781187, 0.707106781187, 2.16489014059e-17]}
    T_world_tag_mapped: {translation_m: [2.2, 0, 0.9], quaternion_xyzw: [-2.16489014059e-17, -0.707106781187, 0.707106781187, 2.16489014059e-17]}
  - id: 21
    rendered_id: 21
    size_m: 0.16
    T_world_tag: {translation_m: [5, 2, 0.9], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
    T_world_tag_mapped: {translation_m: [5, 2, 0.9], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
  - id: 22
    rendered_id: 22
    size_m: 0.16
    T_world_tag: {translation_m: [1.2, 4, 0.9], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
    T_world_tag_mapped: {translation_m: [1.2, 4, 0.9], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
  - id: 23
    rendered_id: 23
    size_m: 0.16
    T_world_tag: {translation_m: [0, 1.5, 0.9], quaternion_xyzw: [-0.5, -0.5, 0.5, 0.5]}
    T_world_tag_mapped: {translation_m: [0, 1.5, 0.9], quaternion_xyzw: [-0.5, -0.5, 0.5, 0.5]}
  - id: 24
    rendered_id: 24
    size_m: 0.16
    T_world_tag: {translation_m: [5, 3.3, 1.2], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
    T_world_tag_mapped: {translation_m: [5, 3.3, 1.2], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
  - id: 25
    rendered_id: 25
    size_m: 0.16
    T_world_tag: {translation_m: [3, 4, 1.2], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
    T_world_tag_mapped: {translation_m: [3, 4, 1.2], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
faults:
  slip_bursts:
    []
  depth_gaps:
    []
