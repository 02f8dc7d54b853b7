name: one
name: two
source: {plugin: synthetic_scene, plugin: sequence_folder, params: {width: 1, width: 2}}
nodes: []
