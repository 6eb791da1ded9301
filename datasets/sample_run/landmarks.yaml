# known landmarks: tag family; per tag id, edge size, pose in the world
family: tag36h11
tags:
  - id: 20
    size_m: 0.16
    T_world_tag: {translation_m: [2.2, 0, 0.9], quaternion_xyzw: [-2.16489014059e-17, -0.707106781187, 0.707106781187, 2.16489014059e-17]}
  - id: 21
    size_m: 0.16
    T_world_tag: {translation_m: [5, 2, 0.9], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
  - id: 22
    size_m: 0.16
    T_world_tag: {translation_m: [1.2, 4, 0.9], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
  - id: 23
    size_m: 0.16
    T_world_tag: {translation_m: [0, 1.5, 0.9], quaternion_xyzw: [-0.5, -0.5, 0.5, 0.5]}
  - id: 24
    size_m: 0.16
    T_world_tag: {translation_m: [5, 3.3, 1.2], quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]}
  - id: 25
    size_m: 0.16
    T_world_tag: {translation_m: [3, 4, 1.2], quaternion_xyzw: [-0.707106781187, -2.16489014059e-17, 2.16489014059e-17, 0.707106781187]}
