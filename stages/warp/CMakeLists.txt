# Bird's-eye warp: plane frame, homography (closed form or fitted), warped colour and mask.
dirtflow_stage(warp
  SOURCES birdseye_warp.cpp)
