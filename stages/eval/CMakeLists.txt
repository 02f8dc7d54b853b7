dirtflow_stage(eval SOURCES cell_metric.cpp object_metric.cpp eval_report.cpp eval_shard.cpp
  DEPS dirtflow::stage_common dirtflow::stage_io nlohmann_json::nlohmann_json)
