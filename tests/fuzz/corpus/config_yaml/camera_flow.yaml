{width: 4, height: 3, fx: 1e2, fy: 0x64, cx: -1.5, cy: .5, depth_scale: 1000}
