source: &s {plugin: synthetic_scene, params: {width: !!int "12"}}
nodes: [*s]
sinks: ~
