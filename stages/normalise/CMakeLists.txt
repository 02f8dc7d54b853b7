dirtflow_stage(normalise
  SOURCES artificial_dirt.cpp
  DEPS dirtflow_stage_saliency)
