dirtflow_stage(thin_structure SOURCES thin_structure.cpp)
