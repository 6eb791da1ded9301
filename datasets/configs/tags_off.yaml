# Benchmark rows "tags off": no AprilTag observations, so only odometry, ICP and (in window
# mode) geometric loop closures hold the trajectory together.
use_landmarks: false
