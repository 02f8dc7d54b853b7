dirtflow_stage(floor_model SOURCES floor_model.cpp)
