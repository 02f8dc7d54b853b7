dirtflow_stage(synth
  SOURCES synth_params.cpp floor_texture.cpp dirt_items.cpp synthetic_scene.cpp contact_sheet.cpp
  DEPS dirtflow_stage_common)
