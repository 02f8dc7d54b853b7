# Ground plane segmentation: PCL RANSAC floor search and the fixed-plane variant.
dirtflow_stage(segmentation
  SOURCES ground_segmentation.cpp
  DEPS dirtflow_pcl)
