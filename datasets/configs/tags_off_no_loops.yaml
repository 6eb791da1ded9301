# Ablation: tags off and loop closing off (the window as it was before loop closures).
use_landmarks: false
loop_closure: {enabled: false}
