source: [plugin: synthetic_scene
nodes: {
