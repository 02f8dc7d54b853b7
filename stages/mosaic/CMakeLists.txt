dirtflow_stage(mosaic SOURCES floor_mosaic.cpp map_picture.cpp DEPS dirtflow_stage_dirt_map)
