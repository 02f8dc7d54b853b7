dirtflow_stage(synth
  SOURCES synth_params.cpp floor_texture.cpp dirt_items.cpp synthetic_scene.cpp contact_sheet.cpp
          photo_floors.cpp
  DEPS dirtflow_stage_common yaml-cpp)
# The per-pixel render loops are the hot path of every test graph: -O3 lets GCC vectorise them.
target_compile_options(dirtflow_stage_synth PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
