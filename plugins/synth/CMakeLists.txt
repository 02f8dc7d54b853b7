dirtflow_plugin(synth SOURCES synth_plugin.cpp synth_params_schema.cpp synth_command.cpp
  DEPS dirtflow_plugin_common dirtflow::stage_synth dirtflow::stage_io CLI11::CLI11)
