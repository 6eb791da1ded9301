mode: window
keyframes: {min_translation_m: 0.1, min_rotation_deg: 5, max_interval_s: 1}
tags: {family: tag36h11, decimate: 1}
map: {resolution_m: 0.05, max_range_m: 5}
window: {window_size: 10}
kf: {tag_gate_chi2: 20}
wheel_odometry: {scale_sigma: 0.01}
