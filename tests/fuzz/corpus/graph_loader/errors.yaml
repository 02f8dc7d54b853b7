#set nosuch.param=1
#set segment.mode=[1, 2]
#set broken
name: errors
threads: 1000
max_inflight: 4
plugin_path: [no/such/folder]
source: {plugin: rgbd_reader, params: {bag: x.bag, tf_topics: [/tf, 3]}}
nodes:
  - name: segment
    plugin: ground_ransack
    params: {inlier_distance: 1e400, iterations: 0, normal: [1, 2]}
  - name: segment
    plugin: threshold
    after: [nowhere, segment]
    params: {low: 0.9, high: 0.1}
  - name: Bad-Name
    plugin: map_writer
sinks:
  - {name: a, plugin: map_writer}
  - {name: b, plugin: map_writer}
  - {name: c, plugin: ground_ransac}
