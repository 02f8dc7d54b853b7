source: {plugin: sequence_folder, params: {path: data/office-paper1}}
sinks:
  - {name: w, plugin: frame_debug_writer}
