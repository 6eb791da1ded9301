# The benchmark suite run by scripts/bench.sh (slam_benchmark --suite). Simulated runs are
# generated once into datasets/runs/ (regenerated when the recipe changes); real data is read
# from ../shared/data and skipped when absent. Paths are relative to the repository root.
runs:
  - {name: corridor_s1, scenario: corridor_loop, seed: 1}
  - {name: corridor_s2, scenario: corridor_loop, seed: 2}
  - {name: corridor_s3, scenario: corridor_loop, seed: 3}
  - {name: corridor_s4, scenario: corridor_loop, seed: 4}
  - {name: corridor_s5, scenario: corridor_loop, seed: 5}
  # Faults: a wheel-slip burst, 20 s without depth frames, a tag moved 0.5 m from its mapped
  # pose, a mis-identified tag (printed with another id), a kidnap.
  - {name: corridor_slip, scenario: corridor_loop, seed: 1, args: ["--slip-burst", "30,3,0.3"]}
  - {name: corridor_depth_gap, scenario: corridor_loop, seed: 1, args: ["--depth-gap", "40,20"]}
  - {name: corridor_moved_tag, scenario: corridor_loop, seed: 1, args: ["--move-landmark", "3,0.5,0,0"]}
  - {name: corridor_misidentified_tag, scenario: corridor_loop, seed: 1, args: ["--misidentify", "5,9"]}
  # Kidnap: at 45 s the robot is lifted and carried 2 m along the corridor in 4 s (encoders and
  # cameras off); the next tag (6) comes 3.3 m after the put-down.
  - {name: corridor_kidnap, scenario: corridor_loop, seed: 1, args: ["--kidnap", "45,4,2"]}
  - {name: room, scenario: room, seed: 1}
  - {name: 7scenes, import_7scenes: ../shared/data/7scenes_redkitchen_seq01, modes: [icp, window]}
  - {name: mrclam_robot1, mrclam: ../shared/data/utias_mrclam_dataset6, robot: 1}
