dirtflow_stage(fusion SOURCES evidence_fusion.cpp)
