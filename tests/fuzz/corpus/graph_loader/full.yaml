#set segment.iterations=50
#set source.width=320
name: fuzz_full
description: every section, a fan-out and a join
threads: 2
max_in_flight: 4
source:
  plugin: synthetic_scene
  params: {width: 640, floor: kitchen, seed: 7}
nodes:
  # floor plane
  - name: segment
    plugin: ground_ransac
    params:
      inlier_distance: 0.02
      iterations: 200
      refine: false
      mode: exact
      normal: [0, 0.1, 0.99]
      window: [5, 5]
  - name: left
    plugin: probe
    after: [segment]
    params: {reads: [floor_mask], writes: ["saliency:cv::Mat"]}
  - name: right
    plugin: probe
    after: [segment]
    params: {reads: [image], output: score}
  - name: threshold
    plugin: threshold
    after: [left, right]
    params: {kernel: 3, dirt_threshold: 0.15, low: 0.2, high: 0.8}
sinks:
  - {name: map, plugin: map_writer, params: {basename: dirt_map}}
  - name: debug
    plugin: frame_debug_writer
    after: [threshold]
    params: {every: 5, evidence: [saliency, score]}
