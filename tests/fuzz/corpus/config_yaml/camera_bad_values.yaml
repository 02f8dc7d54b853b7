width: 640
width: 320
height: -4
fx: .nan
fy: [1]
cx: abc
cy: 1
depth_scale: 0
