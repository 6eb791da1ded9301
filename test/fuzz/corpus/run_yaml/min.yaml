tof:
  intrinsics: {width_px: 8, height_px: 6, fx_px: 10, fy_px: 10, cx_px: 3.5, cy_px: 2.5}
