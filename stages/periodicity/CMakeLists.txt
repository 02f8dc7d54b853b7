dirtflow_stage(periodicity SOURCES periodic_texture.cpp)
