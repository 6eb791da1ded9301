family: tag36h11
tags:
  - id: 0
    size_m: 0.16
    T_world_tag: {translation_m: [1, 2, 0.5], quaternion_xyzw: [0, 0, 0.7071068, 0.7071068]}
  - {id: 7, size_m: 0.2, T_world_tag: {translation_m: [3, 0, 0.5], quaternion_xyzw: [0, 0, 0, 1]}}
