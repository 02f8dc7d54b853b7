dirtflow_stage(dirt_map SOURCES dirt_map.cpp DEPS dirtflow::stage_common)
