source: {plugin: synthetic_scene}
nodes:
  - {name: a, plugin: probe, after: [b], params: {reads: [x]}}
  - {name: b, plugin: probe, after: [a], params: {writes: [x]}}
  - {name: c, plugin: probe, params: {writes: ["image:int"], reads: [missing]}}
  - {name: d, plugin: probe, after: [source], params: {writes: [image]}}
sinks:
  - {name: s, plugin: map_writer, after: [c, d]}
