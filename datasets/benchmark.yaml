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
  # Loop closing (issue 20): the corridor seeds with tags off (entries reuse the runs simulated
  # above, so they must come after them), the same without loop closing (ablation), a wrong
  # closure injected on purpose (compare with corridor_s1_notags), and 7-Scenes with loop closing
  # (the window row of `7scenes` above already has it on by default).
  - {name: corridor_s1_notags, run: datasets/runs/corridor_s1, config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_s2_notags, run: datasets/runs/corridor_s2, config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_s3_notags, run: datasets/runs/corridor_s3, config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_s4_notags, run: datasets/runs/corridor_s4, config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_s5_notags, run: datasets/runs/corridor_s5, config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_s1_notags_no_loops, run: datasets/runs/corridor_s1, config: datasets/configs/tags_off_no_loops.yaml, modes: [window]}
  - {name: corridor_s1_notags_false_loop, run: datasets/runs/corridor_s1, config: datasets/configs/tags_off_false_loop.yaml, modes: [window]}
  # Revisits (issue 20): the corridor driven twice with tags off, and the same with a kidnap in the
  # second lap (at 150 s, carried 2 m in 4 s): the geometric search must not take closures across
  # the break (0 false); the appearance index re-anchors it at a first-lap keyframe.
  - {name: corridor_2laps_notags, scenario: corridor_loop, seed: 1, args: ["--laps", "2"], config: datasets/configs/tags_off.yaml, modes: [icp, window]}
  - {name: corridor_2laps_kidnap_notags, scenario: corridor_loop, seed: 1, args: ["--laps", "2", "--kidnap", "150,4,2"], config: datasets/configs/tags_off.yaml, modes: [icp, window]}
