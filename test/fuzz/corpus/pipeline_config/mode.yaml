mode: kf
