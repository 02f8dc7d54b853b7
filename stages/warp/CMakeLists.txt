# Bird's-eye warp: plane frame, homography (closed form or fitted), warped colour and mask;
# camera_view: the unwarped camera image as a projective view (2012 "no warp" system).
dirtflow_stage(warp
  SOURCES birdseye_warp.cpp camera_view.cpp view_inputs.cpp)
