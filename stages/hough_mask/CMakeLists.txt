dirtflow_stage(hough_mask SOURCES line_mask.cpp)
