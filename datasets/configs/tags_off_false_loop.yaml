# False-loop injection: tags off, and at keyframe 200 a wrong closure claims the robot is where it
# was 60 keyframes earlier (identity relative pose, 1 cm / 0.5 deg information). The switchable
# constraint must neutralise it: compare the ATE with the tags_off row of the same run.
use_landmarks: false
loop_closure: {inject_false_loop_at_keyframe: 200, inject_false_loop_gap: 60}
