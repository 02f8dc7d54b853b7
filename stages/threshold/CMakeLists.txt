dirtflow_stage(threshold SOURCES dirt_blobs.cpp DEPS dirtflow::stage_common)
